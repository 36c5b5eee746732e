//! The study file `genmat report` reads: TOML with every key optional,
//! parsed and validated here (the command line only names the file), so
//! every bad value names its key's line.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::integrands::{IntegrandKind, SCENE_DIMS, SceneDims};
use super::samplers::{NetSampler, PaddedSobolOwen, SamplerKind};
use super::{Sampler, Study};
use crate::error::{Error, Location, Result};
use crate::formats::{Loaded, ReadOptions, read_str};
use crate::net::DigitalNet;
use crate::points::Randomization;

pub use crate::limits::MAX_REPLICATES;
use crate::limits::MAX_STUDY_LOG2_N as MAX_LOG2_N;

/// The study file as written (serde), every value with its place.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Raw {
    samplers: Option<Spanned<Vec<String>>>,
    matrices: Option<Spanned<Vec<String>>>,
    randomize: Option<Spanned<Vec<String>>>,
    integrands: Option<Spanned<Vec<String>>>,
    dims: Option<Spanned<Vec<usize>>>,
    min_log2_n: Option<Spanned<u32>>,
    max_log2_n: Option<Spanned<u32>>,
    replicates: Option<Spanned<usize>>,
    seed: Option<u64>,
    scene_spec: Option<Spanned<String>>,
}

/// A study ready to run: its samplers (built-in ones and each matrix file
/// under each randomization) and what to run them on.
pub struct PlannedStudy {
    /// The samplers, in the file's order (built-in ones first).
    pub samplers: Vec<Box<dyn Sampler>>,
    /// The study.
    pub study: Study,
    /// What the report should say of how it read the file (the padded
    /// sampler's pairing by the scene spec's names).
    pub notes: Vec<String>,
}

/// Where messages point: the file and the line of a key's value.
struct Place<'a> {
    source: String,
    text: &'a str,
}

impl Place<'_> {
    fn line<T>(&self, x: &Option<Spanned<T>>) -> Option<usize> {
        x.as_ref()
            .map(|v| self.text[..v.span().start].matches('\n').count() + 1)
    }

    fn error(&self, line: Option<usize>, msg: impl Into<String>) -> Error {
        Error::input_at(
            Location {
                source: Some(self.source.clone()),
                line,
                column: None,
            },
            msg.into(),
        )
    }
}

fn value<T: Clone>(x: &Option<Spanned<T>>) -> Option<T> {
    x.as_ref().map(|v| v.get_ref().clone())
}

/// Read a study file (`None`: every default) — `quick` for the smaller
/// default study (N up to 2^13, 8 replicates, dims 2 and 4; otherwise up
/// to 2^18, 24 replicates, dims 2, 4 and 8) — and build its samplers,
/// reading its matrix files and its scene spec relative to the file.
///
/// # Errors
/// [`Error::Input`] naming the file and the key's line for every bad value
/// (unknown sampler, integrand or randomization, an empty list that leaves
/// nothing to run, N past 2^24, dims outside 1 to 64 or past a matrix
/// file's, replicates outside 1 to [`MAX_REPLICATES`], a scene spec
/// without a scene dimension), and the matrix files' and scene spec's own
/// errors.
pub fn read_study(path: Option<&Path>, quick: bool) -> Result<PlannedStudy> {
    let (text, source, dir) = match path {
        None => (String::new(), "report".to_string(), PathBuf::from(".")),
        Some(p) => (
            read_text(p)?,
            p.display().to_string(),
            p.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        ),
    };
    let place = Place {
        source,
        text: &text,
    };
    let raw: Raw = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start].matches('\n').count() + 1);
        place.error(line, e.message().trim())
    })?;
    let mut samplers = builtin_samplers(&raw, &place)?;
    let (scene, names) = scene_dims(&raw, &place, &dir)?;
    let mut notes = Vec::new();
    if let Some(names) = names {
        // pbrt pairs its 2D samples as the renderer asks for them: by the
        // spec's names, not by position (a 1D time between pairs).
        for s in samplers.iter_mut() {
            if s.name() == "padded-sobol-owen" {
                let padded = PaddedSobolOwen::paired_by_names(&names);
                let groups: Vec<String> = padded
                    .samples(names.len())
                    .iter()
                    .map(|g| {
                        let n: Vec<&str> = g.iter().map(|&d| names[d].as_str()).collect();
                        format!("({})", n.join(", "))
                    })
                    .collect();
                notes.push(format!(
                    "padded-sobol-owen samples by the scene spec's names: {}",
                    groups.join(" ")
                ));
                *s = Box::new(padded);
            }
        }
    }
    let min_s = matrix_samplers(&raw, &place, &dir, &mut samplers)?;
    if samplers.is_empty() {
        return Err(place.error(
            place.line(&raw.samplers),
            "the study has no sampler: `samplers` is empty and no `matrices` are given",
        ));
    }
    let study = study_of(&raw, &place, quick, scene, min_s)?;
    Ok(PlannedStudy {
        samplers,
        study,
        notes,
    })
}

/// A file the study names, as text: a file that cannot be read or is not
/// UTF-8 is bad input (exit 2), named.
fn read_text(p: &Path) -> Result<String> {
    let name = p.display().to_string();
    let bytes = std::fs::read(p)
        .map_err(|e| Error::input_at(Location::source(&name), format!("cannot read: {e}")))?;
    crate::error::text_of(&name, bytes)
}

/// The built-in samplers the file names (every one by default).
fn builtin_samplers(raw: &Raw, place: &Place) -> Result<Vec<Box<dyn Sampler>>> {
    match value(&raw.samplers) {
        None => Ok(SamplerKind::all().map(SamplerKind::build).collect()),
        Some(names) => names
            .iter()
            .map(|n| {
                let kind: SamplerKind = n
                    .parse()
                    .map_err(|e: Error| place.error(place.line(&raw.samplers), message(&e)))?;
                Ok(kind.build())
            })
            .collect(),
    }
}

/// An input error's message without its place.
fn message(e: &Error) -> String {
    match e {
        Error::Input(i) => i.message.clone(),
        other => other.to_string(),
    }
}

/// The scene's dimensions by the scene spec's names (the same layout for
/// every sampler, as in the renderer the spec describes); `light_u` also
/// matches `light1_u`, the first of several lights.
fn scene_dims(raw: &Raw, place: &Place, dir: &Path) -> Result<(SceneDims, Option<Vec<String>>)> {
    let Some(f) = &raw.scene_spec else {
        return Ok((SceneDims::default(), None));
    };
    let path = dir.join(f.get_ref());
    let spec = crate::spec::parse_spec(&read_text(&path)?, &path.display().to_string())?;
    let names = spec.dim_names().to_vec();
    let at = SceneDims::by_names(&names).map_err(|want| {
        place.error(
            place.line(&raw.scene_spec),
            format!(
                "scene_spec {}: no dimension named `{want}` (the scene reads {})",
                path.display(),
                SCENE_DIMS.join(", ")
            ),
        )
    })?;
    Ok((at, Some(names)))
}

/// Each matrix file under each randomization, appended to `samplers`;
/// the fewest dimensions a file has (64, Sobol's, without files).
fn matrix_samplers(
    raw: &Raw,
    place: &Place,
    dir: &Path,
    samplers: &mut Vec<Box<dyn Sampler>>,
) -> Result<usize> {
    let line = place.line(&raw.randomize);
    // Checked whether or not there are matrix files to use them on.
    let randomizations = value(&raw.randomize)
        .unwrap_or_else(|| vec!["owen".into()])
        .into_iter()
        .map(|r| {
            let kind: Randomization = r
                .parse()
                .map_err(|e: Error| place.error(line, message(&e)))?;
            Ok((r, kind))
        })
        .collect::<Result<Vec<_>>>()?;
    let files = value(&raw.matrices).unwrap_or_default();
    if !files.is_empty() && randomizations.is_empty() {
        return Err(place.error(
            line,
            "`randomize` is empty: each file under `matrices` needs at least one (\"none\" for the plain net)",
        ));
    }
    let mut min_s = super::samplers::SOBOL_DIMS;
    for file in files {
        let path = dir.join(&file);
        let name = path.display().to_string();
        let net = match read_str(&read_text(&path)?, &name, None, ReadOptions::default())? {
            Loaded::Net(n) => n,
            Loaded::Sobol { table, .. } => DigitalNet::sobol(
                &table,
                &(0..table.n_dims().min(64)).collect::<Vec<_>>(),
                32,
                32,
            )?,
        };
        min_s = min_s.min(net.n_dims());
        let stem = path
            .file_stem()
            .map_or(file.clone(), |s| s.to_string_lossy().into_owned());
        for (r, kind) in &randomizations {
            samplers.push(Box::new(NetSampler::randomized(
                &format!("{stem}-{r}"),
                net.clone(),
                *kind,
            )));
        }
    }
    Ok(min_s)
}

/// The study's integrands, sizes and replicates, checked against the
/// samplers' `min_s` dimensions.
fn study_of(
    raw: &Raw,
    place: &Place,
    quick: bool,
    scene: SceneDims,
    min_s: usize,
) -> Result<Study> {
    let integrands: Vec<IntegrandKind> = match value(&raw.integrands) {
        None => IntegrandKind::ALL.to_vec(),
        Some(names) => names
            .iter()
            .map(|i| {
                i.parse()
                    .map_err(|e: Error| place.error(place.line(&raw.integrands), message(&e)))
            })
            .collect::<Result<_>>()?,
    };
    let (lo, hi, reps, dims) = if quick {
        (4, 13, 8, vec![2, 4])
    } else {
        (4, 18, 24, vec![2, 4, 8])
    };
    let study = Study {
        integrands,
        dims: value(&raw.dims).unwrap_or(dims),
        log2_n: value(&raw.min_log2_n).unwrap_or(lo)..=value(&raw.max_log2_n).unwrap_or(hi),
        replicates: value(&raw.replicates).unwrap_or(reps),
        seed: raw.seed.unwrap_or(1),
        scene,
    };
    if study.log2_n.is_empty() || *study.log2_n.end() > MAX_LOG2_N {
        return Err(place.error(
            place.line(&raw.max_log2_n).or(place.line(&raw.min_log2_n)),
            format!("expected min_log2_n <= max_log2_n <= {MAX_LOG2_N}"),
        ));
    }
    if study.dims.iter().any(|&d| d == 0 || d > 64) {
        return Err(place.error(place.line(&raw.dims), "dims must be between 1 and 64"));
    }
    let scene_needs = if study.integrands.contains(&IntegrandKind::Scene) {
        scene.of
    } else {
        0
    };
    let needs = study
        .dims
        .iter()
        .copied()
        .max()
        .unwrap_or(0)
        .max(scene_needs);
    if needs > min_s {
        return Err(place.error(
            None,
            format!(
                "the study needs {needs} dimensions (dims, or the scene's: 7, or scene_spec's count); a matrix file has only {min_s}"
            ),
        ));
    }
    if !(1..=MAX_REPLICATES).contains(&study.replicates) {
        return Err(place.error(
            place.line(&raw.replicates),
            format!(
                "replicates = {}: expected 1 to {MAX_REPLICATES}",
                study.replicates
            ),
        ));
    }
    Ok(study)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(text: &str) -> Result<PlannedStudy> {
        let dir = std::env::temp_dir().join(format!("genmat-study-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("s{}.toml", text.len()));
        std::fs::write(&p, text).unwrap();
        let out = read_study(Some(&p), true);
        std::fs::remove_file(&p).unwrap();
        out
    }

    #[test]
    fn a_study_file_is_read_into_kinds_with_the_quick_defaults() {
        let s = study(
            "samplers = [\"halton\", \"sobol-owen\"]\nintegrands = [\"scene\", \"heaviside\"]\n",
        )
        .unwrap();
        let names: Vec<String> = s.samplers.iter().map(|x| x.name()).collect();
        assert_eq!(names, ["halton", "sobol-owen"]);
        assert_eq!(
            s.study.integrands,
            [IntegrandKind::Scene, IntegrandKind::Heaviside]
        );
        assert_eq!(
            (
                s.study.dims.clone(),
                s.study.log2_n.clone(),
                s.study.replicates
            ),
            (vec![2, 4], 4..=13, 8)
        );
        let all = read_study(None, false).unwrap();
        assert_eq!(all.samplers.len(), super::super::SAMPLERS.len());
        assert_eq!(all.study.integrands, IntegrandKind::ALL);
        assert_eq!(all.study.log2_n, 4..=18);
    }

    #[test]
    fn every_bad_value_names_its_line() {
        for (text, line, words) in [
            (
                "seed = 1\nsamplers = [\"sobel\"]\n",
                2,
                "unknown sampler `sobel`",
            ),
            ("integrands = [\"gauss\"]\n", 1, "unknown integrand `gauss`"),
            ("\nrandomize = [\"owen2\"]\n", 2, "owen2"),
            ("replicates = 0\n", 1, "replicates = 0"),
            ("\n\nmax_log2_n = 25\n", 3, "max_log2_n <= 24"),
            ("dims = [65]\n", 1, "between 1 and 64"),
            ("samplers = []\n", 1, "no sampler"),
            ("colour = 1\n", 1, "unknown field"),
        ] {
            let e = study(text).err().expect(text).to_string();
            assert!(
                e.contains(&format!("line {line}")) && e.contains(words),
                "{text:?}: {e}"
            );
            assert!(matches!(study(text), Err(Error::Input(_))));
        }
        let e = study("matrices = [\"nowhere.json\"]\n").err().unwrap();
        assert!(
            matches!(&e, Error::Input(_)) && e.to_string().contains("nowhere.json"),
            "{e}"
        );
    }
}
