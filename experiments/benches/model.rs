//! The model's hot path: one 0.04 s slice (`Model::step`, both integrators),
//! the foot and hip positions of a posture (`Kinematics::of`), a slice with
//! kinematics and failure checks (`Walker::advance`), and one
//! hill-climbing step of 6.2.4 (the 27 successors advanced, evaluated and
//! sorted, as `Searcher` does), from a real start posture of chapter 6.
//!
//! `cargo bench -p experiments --bench model`; `bench/run.sh` reads the
//! medians from `target/criterion/model/*/new/estimates.json`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use model::{BipedState, Integrator, Model, ModelParams, Terrain, Walker};
use skills::search::{SearchParams, Searcher};
use skills::starts::{StartPositionsParams, find_posture};

fn model(integrator: Integrator) -> Model {
    Model::new(ModelParams {
        integrator,
        ..ModelParams::default()
    })
}

/// The first start cell of 6.2.2 that has a posture, both feet down.
fn start_walker(model: &Model) -> Walker {
    let params = StartPositionsParams::default();
    let q = (0..params.cells())
        .find_map(|i| find_posture(model, &params.cell(i), params.grid).0)
        .expect("some start cell has a posture");
    Walker::at_origin(BipedState::at_rest(q))
}

/// What `Searcher::successors` does: advance under all 27 commands,
/// evaluate the survivors, sort them by E.
fn successors(s: &Searcher<'_>, w: &Walker) -> usize {
    let mut out = Vec::with_capacity(27);
    for (i, &u) in s.commands.iter().enumerate() {
        if let Ok(n) = w.advance(s.model, s.terrain, u) {
            out.push((s.eval.eval(s.model, s.terrain, &n), i as u8, n));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.len()
}

fn slices(c: &mut Criterion) {
    let mut g = c.benchmark_group("model");
    let terrain = Terrain::flat();
    for (name, integrator) in [
        ("euler", Integrator::SemiImplicitEuler),
        ("exact", Integrator::Exact),
    ] {
        let m = model(integrator);
        let w = start_walker(&m);
        let u = m.neutral();
        g.bench_function(format!("step_{name}"), |b| {
            b.iter(|| m.step(black_box(&w.state), black_box(u)))
        });
        g.bench_function(format!("kinematics_{name}"), |b| {
            b.iter(|| black_box(&w).kinematics(&m))
        });
        g.bench_function(format!("advance_{name}"), |b| {
            b.iter(|| black_box(&w).advance(&m, &terrain, black_box(u)))
        });
    }
    g.finish();
}

fn search(c: &mut Criterion) {
    let mut g = c.benchmark_group("search");
    let terrain = Terrain::flat();
    let m = model(ModelParams::default().integrator);
    let before = start_walker(&m);
    // Every step's search begins just after the support exchange.
    let w = before.exchange(&m);
    for (name, params) in [
        ("thesis", SearchParams::thesis(false)),
        ("gaitfarm", SearchParams::gaitfarm()),
    ] {
        let s = Searcher::new(&m, &terrain, &params, [1.0; 7], &before);
        g.bench_function(format!("hill_climb_step_27_{name}"), |b| {
            b.iter(|| successors(&s, black_box(&w)))
        });
    }
    let params = SearchParams::thesis(false);
    let s = Searcher::new(&m, &terrain, &params, [1.0; 7], &before);
    g.bench_function("greedy_whole_step", |b| {
        b.iter(|| s.step(black_box(&before)))
    });
    g.finish();
}

criterion_group!(benches, slices, search);
criterion_main!(benches);
