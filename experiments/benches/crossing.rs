//! Chapter 8's search node: one modified gait executed and evaluated in
//! front of a fence (`crossing::execute`), and one depth-1 level of the
//! crossing search (every modification of a gait, each executed), from a
//! real start posture of chapter 6 with the thesis's example gait.
//!
//! `cargo bench -p experiments --bench crossing`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use model::{BipedState, Model, ModelParams, Obstacle, ObstacleKind, Terrain, Walker};
use skills::codes::CodeTable;
use skills::codes::EXAMPLE_GAIT;
use skills::crossing::execute;
use skills::modify::{Modification, successors};
use skills::starts::{StartPositionsParams, find_posture};

fn node(c: &mut Criterion) {
    let mut p = ModelParams::default();
    p.contact.max_sink_m = p.contact.crossing_max_sink_m;
    let m = Model::new(p);
    let table = CodeTable::new(&p, Some([0.0, 0.657, 0.0]));
    let sp = StartPositionsParams::default();
    let q = (0..sp.cells())
        .find_map(|i| find_posture(&m, &sp.cell(i), sp.grid).0)
        .expect("some start cell has a posture");
    let w = Walker::at_origin(BipedState::at_rest(q));
    let front = w.foot[0].max(w.free_foot(&m)[0]);
    let terrain = Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Wall,
            x: front + 0.006,
            height: 0.008,
            width: 0.0,
        }],
    };
    let g = Modification::Add(0)
        .apply(&EXAMPLE_GAIT, 12)
        .expect("a successor");
    let mut group = c.benchmark_group("crossing");
    group.bench_function("node", |b| {
        b.iter(|| execute(&m, &terrain, &table, black_box(&w), black_box(&g)).value)
    });
    group.bench_function("level_of_14", |b| {
        b.iter(|| {
            successors(black_box(&EXAMPLE_GAIT), 12)
                .iter()
                .map(|(_, s)| execute(&m, &terrain, &table, &w, s).value)
                .fold(f64::NEG_INFINITY, f64::max)
        })
    });
    group.finish();
}

criterion_group!(benches, node);
criterion_main!(benches);
