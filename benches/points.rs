//! Point generation beside the peers, in one run: fills of 2^20 points x 16
//! dimensions (Joe–Kuo Sobol') into a buffer, unscrambled and
//! Owen-scrambled, against the `sobol` crate; random access as a renderer
//! asks for it — every pixel of a 256 x 256 image with its own seed, 16
//! samples a pixel, 16 dimensions a sample — against `sobol_burley`'s
//! Owen-scrambled `sample` and `sample_4d` (which stop at 2^16 samples, so
//! the index stays below that).
//!
//!     cargo bench --bench points
//!
//! Every group counts coordinates, so criterion's "elem/s" is coordinates
//! per second; figures and their reading are in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use genmat::points::{Net32, NoScramble, Order, Owen, PointStream};
use genmat::{DigitalNet, JoeKuoTable};
use sobol::Sobol;
use sobol::params::JoeKuoD6;

const LOG_N: usize = 20;
const N: usize = 1 << LOG_N;
const DIMS: usize = 16;

fn sobol_net(log_n: usize) -> (DigitalNet, Vec<usize>) {
    let all: Vec<usize> = (0..DIMS).collect();
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &all, log_n, 32).unwrap();
    (net, all)
}

fn fills(c: &mut Criterion) {
    let (net, all) = sobol_net(LOG_N);
    let plain = Net32::new(&net, &all).unwrap();
    let owen = Net32::for_scrambler::<Owen>(&net, &all).unwrap();
    let params = JoeKuoD6::minimal();

    let mut g = c.benchmark_group("fill_2^20x16");
    g.throughput(Throughput::Elements((N * DIMS) as u64));
    g.sample_size(10);

    let mut u = vec![0u32; N * DIMS];
    let mut f = vec![0f32; N * DIMS];
    for (name, order) in [("gray", Order::Gray), ("natural", Order::Natural)] {
        g.bench_function(format!("genmat_u32_none_{name}"), |b| {
            b.iter(|| {
                plain.fill_u32::<NoScramble>(order, 0, 0, &mut u).unwrap();
                black_box(&u);
            })
        });
        g.bench_function(format!("genmat_f32_none_{name}"), |b| {
            b.iter(|| {
                plain.fill_f32::<NoScramble>(order, 0, 0, &mut f).unwrap();
                black_box(&f);
            })
        });
    }
    g.bench_function("genmat_u32_owen_gray", |b| {
        b.iter(|| {
            owen.fill_u32::<Owen>(Order::Gray, 0, 7, &mut u).unwrap();
            black_box(&u);
        })
    });
    g.bench_function("genmat_f32_owen_gray", |b| {
        b.iter(|| {
            owen.fill_f32::<Owen>(Order::Gray, 0, 7, &mut f).unwrap();
            black_box(&f);
        })
    });
    g.bench_function("genmat_f32_owen_gray_portable", |b| {
        b.iter(|| {
            owen.fill_portable::<Owen, f32>(Order::Gray, 0, 7, &mut f)
                .unwrap();
            black_box(&f);
        })
    });
    g.bench_function("genmat_f32_owen_gray_par_fill", |b| {
        b.iter(|| {
            owen.par_fill::<Owen, f32>(Order::Gray, 0, 7, &mut f)
                .unwrap();
            black_box(&f);
        })
    });
    // The general streaming path (any base, 64-bit fractions).
    let mut w = vec![0u64; N * DIMS];
    g.bench_function("genmat_stream_u64_none", |b| {
        b.iter(|| {
            let mut s = PointStream::new(&net, &all, N as u64, Order::Gray).unwrap();
            for p in w.chunks_exact_mut(DIMS) {
                s.next_into(p);
            }
            black_box(&w);
        })
    });
    // Controls: the same 64 MiB written with nothing computed, by memset
    // (`fill(0)`) and by a loop of non-temporal 16-byte stores (what the
    // fills use past 8 MiB) — this machine's store ceiling for the rows
    // above.
    g.bench_function("control_memset", |b| {
        b.iter(|| {
            u.fill(black_box(0));
            black_box(&u);
        })
    });
    #[cfg(target_arch = "x86_64")]
    g.bench_function("control_stream_stores", |b| {
        use std::arch::x86_64::{__m128i, _mm_set1_epi32, _mm_sfence, _mm_stream_si128};
        b.iter(|| {
            let p = u.as_mut_ptr();
            assert_eq!(
                p as usize % 16,
                0,
                "a Vec<u32> this large is 16-byte aligned here"
            );
            // SAFETY: p is 16-byte aligned (checked) and every store is
            // within the buffer's N * DIMS u32 (a multiple of 4); SSE2 is
            // part of x86-64.
            unsafe {
                let v = _mm_set1_epi32(black_box(7));
                for i in (0..N * DIMS).step_by(4) {
                    _mm_stream_si128(p.add(i).cast::<__m128i>(), v);
                }
                _mm_sfence();
            }
            black_box(&u);
        })
    });
    g.bench_function("sobol_crate_u32_none", |b| {
        b.iter(|| {
            let seq = Sobol::<u32>::new(DIMS, &params);
            for (p, out) in seq.take(N).zip(u.chunks_exact_mut(DIMS)) {
                out.copy_from_slice(&p);
            }
            black_box(&u);
        })
    });
    g.bench_function("sobol_crate_f32_none", |b| {
        b.iter(|| {
            let seq = Sobol::<f32>::new(DIMS, &params);
            for (p, out) in seq.take(N).zip(f.chunks_exact_mut(DIMS)) {
                out.copy_from_slice(&p);
            }
            black_box(&f);
        })
    });
    g.finish();
}

/// The same fills into a buffer of 2^12 points (256 KiB, in cache), the
/// position moving on each time: the cost of generation alone, where the
/// 2^20-point group above is bounded by memory bandwidth.
fn fills_in_cache(c: &mut Criterion) {
    let (net, all) = sobol_net(LOG_N);
    let plain = Net32::new(&net, &all).unwrap();
    let owen = Net32::for_scrambler::<Owen>(&net, &all).unwrap();
    const SMALL: usize = 1 << 12;
    let mut g = c.benchmark_group("fill_2^12x16_in_cache");
    g.throughput(Throughput::Elements((SMALL * DIMS) as u64));
    let mut u = vec![0u32; SMALL * DIMS];
    let mut f = vec![0f32; SMALL * DIMS];
    let mut at = 0u64;
    let mut next = move || {
        at = (at + SMALL as u64) % N as u64;
        at
    };
    g.bench_function("genmat_u32_none_gray", |b| {
        b.iter(|| {
            plain
                .fill_u32::<NoScramble>(Order::Gray, next(), 0, &mut u)
                .unwrap();
            black_box(&u);
        })
    });
    g.bench_function("genmat_f32_none_gray", |b| {
        b.iter(|| {
            plain
                .fill_f32::<NoScramble>(Order::Gray, next(), 0, &mut f)
                .unwrap();
            black_box(&f);
        })
    });
    g.bench_function("genmat_u32_owen_gray", |b| {
        b.iter(|| {
            owen.fill_u32::<Owen>(Order::Gray, next(), 7, &mut u)
                .unwrap();
            black_box(&u);
        })
    });
    g.bench_function("genmat_f32_owen_gray", |b| {
        b.iter(|| {
            owen.fill_f32::<Owen>(Order::Gray, next(), 7, &mut f)
                .unwrap();
            black_box(&f);
        })
    });
    g.finish();
}

/// The seed of a pixel, as a renderer derives it.
fn pixel_seed(px: u32) -> u32 {
    px.wrapping_mul(0x9e37_79b9) ^ 0x5bd1_e995
}

const PIXELS: u32 = 256 * 256;
const SPP: u32 = 16;

fn random_access(c: &mut Criterion) {
    let (net, _) = sobol_net(16);
    let all: Vec<usize> = (0..DIMS).collect();
    let owen = Net32::for_scrambler::<Owen>(&net, &all).unwrap();
    let plain = Net32::new(&net, &all).unwrap();

    let mut g = c.benchmark_group("random_access_256x256px_16spp_16d");
    g.throughput(Throughput::Elements(
        PIXELS as u64 * SPP as u64 * DIMS as u64,
    ));
    g.sample_size(10);

    g.bench_function("genmat_sample_f32_owen", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px) as u64;
                for i in 0..SPP {
                    for d in 0..DIMS {
                        acc += owen.sample_f32::<Owen>(i as u64, d, seed);
                    }
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("genmat_sample_4d_f32_owen", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px) as u64;
                for i in 0..SPP {
                    for set in 0..DIMS / 4 {
                        let v = owen.sample_4d_f32::<Owen>(i as u64, set, seed);
                        acc += v[0] + v[1] + v[2] + v[3];
                    }
                }
            }
            black_box(acc)
        })
    });
    // The keys drawn once per pixel and group, as a renderer can.
    g.bench_function("genmat_sample_4d_f32_keyed_owen", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px) as u64;
                let keys: [[u64; 4]; DIMS / 4] =
                    std::array::from_fn(|set| owen.keys_4d::<Owen>(seed, set));
                for i in 0..SPP {
                    for (set, k) in keys.iter().enumerate() {
                        let v = owen.sample_4d_f32_keyed::<Owen>(i as u64, set, k);
                        acc += v[0] + v[1] + v[2] + v[3];
                    }
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("genmat_sample_4d_u32_keyed_owen", |b| {
        b.iter(|| {
            let mut acc = 0u32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px) as u64;
                let keys: [[u64; 4]; DIMS / 4] =
                    std::array::from_fn(|set| owen.keys_4d::<Owen>(seed, set));
                for i in 0..SPP {
                    for (set, k) in keys.iter().enumerate() {
                        let v = owen.sample_4d_u32_keyed::<Owen>(i as u64, set, k);
                        acc = acc.wrapping_add(v[0] ^ v[1] ^ v[2] ^ v[3]);
                    }
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("genmat_sample_4d_f32_none", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for _ in 0..PIXELS {
                for i in 0..SPP {
                    for set in 0..DIMS / 4 {
                        let v = plain.sample_4d_f32::<NoScramble>(i as u64, set, 0);
                        acc += v[0] + v[1] + v[2] + v[3];
                    }
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("sobol_burley_sample_owen", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px);
                for i in 0..SPP {
                    for d in 0..DIMS as u32 {
                        acc += sobol_burley::sample(i, d, seed);
                    }
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("sobol_burley_sample_4d_owen", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for px in 0..PIXELS {
                let seed = pixel_seed(px);
                for i in 0..SPP {
                    for set in 0..(DIMS / 4) as u32 {
                        let v = sobol_burley::sample_4d(i, set, seed);
                        acc += v[0] + v[1] + v[2] + v[3];
                    }
                }
            }
            black_box(acc)
        })
    });
    g.finish();
}

criterion_group!(benches, fills, fills_in_cache, random_access);
criterion_main!(benches);
