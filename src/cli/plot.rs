//! `genmat plot`: a 2D projection with its elementary-interval grid, or a
//! heatmap of pairwise t-values, as SVG.

use std::path::PathBuf;

use genmat::eval::plot::{DimLabels, projection_svg, t_heatmap_svg};
use genmat::{Error, Result};

use super::common::{MatrixArgs, write_output};

#[derive(clap::Args, Debug)]
#[command(
    about = "Plot a 2D projection with its elementary intervals (--dims I,J) or a t-value heatmap (--t-heatmap)"
)]
pub struct Args {
    #[command(flatten)]
    source: MatrixArgs,
    /// Digits per axis of the elementary intervals drawn (default: m/2 and m - m/2).
    #[arg(long, value_name = "D1,D2")]
    shape: Option<String>,
    /// A heatmap of the t-values of all pairs of (the selected) dimensions.
    #[arg(long = "t-heatmap")]
    t_heatmap: bool,
    /// A spec whose dimension names label the plot (or the matrices' own).
    #[arg(long, value_name = "SPEC")]
    spec: Option<PathBuf>,
    /// Output SVG (default: standard output). Written only on success.
    /// A projection draws at most 2^12 points (the first ones) unless
    /// --m asks for more; the title says when it is cut.
    #[arg(short = 'o', value_name = "OUT.svg")]
    out: Option<PathBuf>,
}

/// The most points a projection plot draws unless `--m` asks for more.
pub const PLOT_POINTS: u64 = 4096;

pub fn run(a: Args) -> Result<()> {
    if let Some(p) = &a.out
        && let Some(ext) = p.extension().map(|e| e.to_string_lossy().to_lowercase())
        && ext != "svg"
    {
        return Err(Error::input_at(
            genmat::error::Location::source(&p.display().to_string()),
            format!(
                "genmat plots are SVG (pure Rust, no font libraries); `.{ext}` is not written: \
                 use a .svg name and convert it (rsvg-convert -o plot.png plot.svg, or any browser)"
            ),
        ));
    }
    let sel = a.source.load(None)?;
    let net = &sel.net;
    let index: Vec<usize> = match &a.source.dims {
        Some(d) => d.0.clone(),
        None => (0..net.n_dims()).collect(),
    };
    let names = match &a.spec {
        Some(p) => {
            let spec =
                genmat::spec::parse_spec(&super::common::read_text(p)?, &p.display().to_string())?;
            let all = spec.dim_names();
            Some(
                index
                    .iter()
                    .map(|&i| all.get(i).cloned().unwrap_or_else(|| i.to_string()))
                    .collect(),
            )
        }
        None => sel.names.clone(),
    };
    let labels = DimLabels { index, names };
    let svg = if a.t_heatmap {
        t_heatmap_svg(net, &labels)?
    } else {
        if net.n_dims() != 2 {
            return Err(Error::invalid(format!(
                "a projection plot needs two dimensions (--dims I,J); {} are selected",
                net.n_dims()
            )));
        }
        // At most 2^12 points unless --m asks for more: all 2^18 of a
        // net draw as a black square (and a 24 MB SVG).
        let b = net.base() as u64;
        let fits = (0..=net.n_cols())
            .take_while(|&k| b.checked_pow(k as u32).is_some_and(|n| n <= PLOT_POINTS))
            .last()
            .unwrap_or(0);
        let cut = a.source.n_cols.is_none() && fits < net.n_cols();
        let shown = if cut {
            net.with_cols(fits)?
        } else {
            net.clone()
        };
        let m = shown.n_cols();
        let shape = match &a.shape {
            None => (m / 2, m - m / 2),
            Some(s) => {
                let parts: Vec<&str> = s.split(',').collect();
                let bad =
                    || Error::invalid(format!("--shape {s}: expected two digit counts D1,D2"));
                if parts.len() != 2 {
                    return Err(bad());
                }
                (
                    parts[0].trim().parse().map_err(|_| bad())?,
                    parts[1].trim().parse().map_err(|_| bad())?,
                )
            }
        };
        projection_svg(&shown, 0, 1, shape, &labels, cut.then_some(net.n_cols()))?
    };
    write_output(a.out.as_deref(), |w| {
        w.write_all(svg.as_bytes())
            .map_err(|e| Error::io("writing the plot", e))
    })
}
