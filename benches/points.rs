//! Gray-code generation of 2^20 points x 16 dimensions into a buffer, u32
//! and f32, beside the `sobol` crate and `sobol_burley` in the same run.
//!
//!     cargo bench --bench points
//!
//! Figures and their reading are in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use genmat::points::{Net32, NoScramble, Order, PointStream};
use genmat::{DigitalNet, JoeKuoTable};
use sobol::Sobol;
use sobol::params::JoeKuoD6;

const LOG_N: usize = 20;
const N: usize = 1 << LOG_N;
const DIMS: usize = 16;

fn gray(c: &mut Criterion) {
    let net = DigitalNet::sobol(
        JoeKuoTable::embedded(),
        &(0..DIMS).collect::<Vec<_>>(),
        LOG_N,
        32,
    )
    .unwrap();
    let all: Vec<usize> = (0..DIMS).collect();
    let table = Net32::new(&net, &all).unwrap();
    let params = JoeKuoD6::minimal();

    let mut g = c.benchmark_group("gray_2^20x16");
    g.throughput(Throughput::Elements((N * DIMS) as u64));
    g.sample_size(10);

    let mut buf_u32 = vec![0u32; N * DIMS];
    g.bench_function("genmat_u32", |b| {
        b.iter(|| {
            table
                .fill_u32::<NoScramble>(Order::Gray, 0, 0, &mut buf_u32)
                .unwrap();
            black_box(&buf_u32);
        })
    });
    let mut buf_f32 = vec![0f32; N * DIMS];
    g.bench_function("genmat_f32", |b| {
        b.iter(|| {
            table
                .fill_f32::<NoScramble>(Order::Gray, 0, 0, &mut buf_f32)
                .unwrap();
            black_box(&buf_f32);
        })
    });
    // The general streaming path (any base, 64-bit fractions).
    let mut buf_u64 = vec![0u64; N * DIMS];
    g.bench_function("genmat_stream_u64", |b| {
        b.iter(|| {
            let mut s = PointStream::new(&net, &all, N as u64, Order::Gray).unwrap();
            for p in buf_u64.chunks_exact_mut(DIMS) {
                s.next_into(p);
            }
            black_box(&buf_u64);
        })
    });
    g.bench_function("sobol_crate_u32", |b| {
        b.iter(|| {
            let seq = Sobol::<u32>::new(DIMS, &params);
            for (p, out) in seq.take(N).zip(buf_u32.chunks_exact_mut(DIMS)) {
                out.copy_from_slice(&p);
            }
            black_box(&buf_u32);
        })
    });
    g.bench_function("sobol_crate_f32", |b| {
        b.iter(|| {
            let seq = Sobol::<f32>::new(DIMS, &params);
            for (p, out) in seq.take(N).zip(buf_f32.chunks_exact_mut(DIMS)) {
                out.copy_from_slice(&p);
            }
            black_box(&buf_f32);
        })
    });
    g.bench_function("sobol_burley_4d_f32_owen", |b| {
        b.iter(|| {
            for (i, out) in buf_f32.chunks_exact_mut(DIMS).enumerate() {
                for set in 0..DIMS / 4 {
                    let v = sobol_burley::sample_4d(i as u32, set as u32, 0);
                    out[set * 4..set * 4 + 4].copy_from_slice(&v);
                }
            }
            black_box(&buf_f32);
        })
    });
    g.finish();
}

criterion_group!(benches, gray);
criterion_main!(benches);
