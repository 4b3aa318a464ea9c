//! The controllers of 7.1 and 7.2 on the look-up tables this model's
//! experiments measure: what a correction does, and a controlled gait from
//! its own start (figure 7.1), pinned.

use ch5::lookup_table;
use ch7::positional_control;
use experiments::Manifest;
use experiments::stage::{Artifacts, StageOutput, TypedStage};
use model::base::rng::unit_rng;
use model::space::{self, index};
use model::*;
use skills::control::positional::PositionalControlParams;
use skills::control::*;
use skills::gaits::{linearise, repeat, testing::gait_from_walk};
use skills::lookup::LookupTable;
use skills::subspaces::Subspaces;

fn manifest() -> Manifest {
    toml::from_str(experiments::manifest::THESIS).unwrap()
}

/// The 5.3.2 table as the lookup-table stage measures it, over the
/// subspaces operator-subspaces finds in this model.
fn lookup() -> LookupTable {
    let d = |n| index(n).unwrap();
    let arts = Artifacts {
        subspaces: Some(Subspaces {
            motors: [
                vec![d("zeta"), d("zeta_rate")],
                vec![d("psi"), d("psi_rate")],
                vec![d("psi"), d("phi"), d("psi_rate"), d("phi_rate")],
            ],
        }),
        ..Artifacts::default()
    };
    let ctx = lookup_table::Trials::prepare(&lookup_table::Inputs::default(), &arts);
    let outputs = (0..60)
        .map(|u| lookup_table::Trials::run_unit(&ctx, u, &mut unit_rng(5, "t", "lut", u)))
        .collect();
    let mut arts = arts;
    lookup_table::Trials::gather(&ctx, outputs, &mut arts, &mut StageOutput::default());
    arts.lookup.unwrap()
}

fn inertial() -> Controller {
    let p = manifest().inertial_control;
    Controller::inertial(&lookup(), p.tolerance_rad.to_array(), p.correction_nm)
}

fn positional() -> Controller {
    let m = manifest();
    let ctx = positional_control::Lookup::prepare(
        &positional_control::Inputs::default(),
        &Artifacts::default(),
    );
    let outputs: Vec<_> = (0..60)
        .map(|u| positional_control::Lookup::run_unit(&ctx, u, &mut unit_rng(5, "t", "pos", u)))
        .collect();
    let table = positional_control::build_table(
        &PositionalControlParams::default(),
        &m.model.torques,
        &outputs,
    );
    Controller::positional(&table, &PositionalControlParams::default())
}

/// Random states of the 5.3 sampler.
fn random_states(n: u64) -> Vec<BipedState> {
    let m = manifest();
    let model = Model::new(m.model);
    (0..n)
        .map(|u| {
            let mut rng = unit_rng(11, "control", "states", u);
            space::random_scene(&mut rng, &model, &m.random_states, &m.environment)
                .walker
                .state
        })
        .collect()
}

/// For every random state and every quantity the controller has an entry
/// for: a reference off by twice the tolerance in either direction makes
/// the controller change a torque, and one slice under the corrected
/// command moves the quantity toward the reference (against the same slice
/// uncorrected).
fn corrects_toward_the_reference(c: &Controller) {
    let model = Model::new(manifest().model);
    let p = model.params();
    let u0 = model.neutral();
    for s in random_states(200) {
        let seen = c.observe(p, &s);
        for (k, rule) in c.rules.iter().enumerate() {
            for dir in [1.0, -1.0] {
                let mut reference = seen.clone();
                reference[k] += dir * 2.0 * rule.tolerance;
                let du = c.correction(&seen, &reference);
                let action = if dir > 0.0 { rule.raise } else { rule.lower };
                let Some(a) = action else {
                    assert_eq!(
                        du,
                        [0.0; 3],
                        "{}: no entry, no action",
                        rule.quantity.name()
                    );
                    continue;
                };
                assert_eq!(
                    du[a.motor],
                    f64::from(a.sign) * c.correction_nm,
                    "{}",
                    rule.quantity.name()
                );
                let mut u = u0;
                for (m, d) in u.u.iter_mut().zip(du) {
                    *m += d;
                }
                let plain = rule.quantity.of(p, &model.step(&s, u0));
                let corrected = rule.quantity.of(p, &model.step(&s, u));
                assert!(
                    (corrected - plain) * dir > 0.0,
                    "{} {dir:+}: {plain} -> {corrected} in {s:?}",
                    rule.quantity.name()
                );
            }
        }
    }
}

#[test]
fn the_inertial_controller_moves_each_controllable_angle_toward_its_reference() {
    let c = inertial();
    let with_entry: Vec<&str> = c
        .rules
        .iter()
        .filter(|r| r.raise.is_some())
        .map(|r| r.quantity.name())
        .collect();
    assert_eq!(with_entry, ["psi", "phi", "zeta"]);
    corrects_toward_the_reference(&c);
}

#[test]
fn the_positional_controller_moves_foot_height_and_foot_x_toward_their_reference() {
    let c = positional();
    let with_entry: Vec<&str> = c
        .rules
        .iter()
        .filter(|r| r.raise.is_some() && r.lower.is_some())
        .map(|r| r.quantity.name())
        .collect();
    // The support hip's sideways position is L sin θ: no motor moves it.
    assert_eq!(with_entry, ["foot_height", "foot_x"]);
    corrects_toward_the_reference(&c);
}

#[test]
fn theta_and_eta_are_left_alone_however_far_they_deviate() {
    let c = inertial();
    let p = manifest().model;
    for s in random_states(20) {
        let seen = c.observe(&p, &s);
        for name in ["theta", "eta"] {
            let k = c
                .rules
                .iter()
                .position(|r| r.quantity.name() == name)
                .unwrap();
            for off in [-0.3, 0.3] {
                let mut reference = seen.clone();
                reference[k] += off;
                assert_eq!(c.correction(&seen, &reference), [0.0; 3], "{name}");
            }
        }
    }
}

#[test]
fn a_correction_is_applied_only_beyond_the_tolerance() {
    let c = inertial();
    let p = manifest().model;
    let s = random_states(1)[0];
    let seen = c.observe(&p, &s);
    for (k, rule) in c.rules.iter().enumerate() {
        let Some(a) = rule.raise else { continue };
        let with = |dev: f64| {
            let mut reference = seen.clone();
            reference[k] += dev;
            c.correction(&seen, &reference)
        };
        assert_eq!(with(0.0), [0.0; 3]);
        assert_eq!(
            with(0.99 * rule.tolerance),
            [0.0; 3],
            "{}",
            rule.quantity.name()
        );
        assert_eq!(with(-0.99 * rule.tolerance), [0.0; 3]);
        assert_ne!(with(1.01 * rule.tolerance)[a.motor], 0.0);
        assert_ne!(with(-1.01 * rule.tolerance)[a.motor], 0.0);
    }
}

#[test]
fn requests_of_two_quantities_on_one_motor_add_up() {
    let up = Some(Action { motor: 0, sign: 1 });
    let down = Some(Action { motor: 0, sign: -1 });
    let rule = |quantity| Rule {
        quantity,
        tolerance: 0.01,
        raise: up,
        lower: down,
    };
    let c = Controller {
        name: "test".into(),
        correction_nm: 0.02,
        rules: vec![rule(Quantity::Psi), rule(Quantity::Phi)],
        step: None,
    };
    assert_eq!(c.correction(&[0.0, 0.0], &[0.1, 0.1]), [0.04, 0.0, 0.0]);
    assert_eq!(c.correction(&[0.0, 0.0], &[0.1, -0.1]), [0.0; 3]);
    assert_eq!(c.correction(&[0.0, 0.0], &[0.1, 0.0]), [0.02, 0.0, 0.0]);
}

#[test]
fn a_controller_round_trips_through_its_file() {
    for c in [inertial(), positional()] {
        assert_eq!(Controller::from_toml(&c.to_toml()).unwrap(), c);
    }
}

#[test]
fn open_loop_on_the_undisturbed_plant_is_plain_gait_repetition() {
    let model = Model::new(manifest().model);
    let terrain = Terrain::flat();
    for (cell, k) in [(189, 3), (175, 5)] {
        let g = gait_from_walk(cell, k);
        let track = Track::of(&model, &g);
        let r = run_controlled(
            &model,
            &terrain,
            &track,
            None,
            &Plant::default(),
            g.walker(),
            50,
            true,
        );
        let plain = repeat(&model, &terrain, g.walker(), &g.commands(), 50);
        assert_eq!((r.repeats, r.failure), (plain.repeats, plain.failure));
        // The first execution is the reference itself.
        assert!(r.deviations[0].iter().flatten().all(|d| *d == 0.0));
    }
}

/// Pins what 7.1's controller does with a linearised gait from its own
/// start on the model of record: how many of 50 executions it survives,
/// against open loop, and the largest deviation of each angle.
#[test]
fn fig7_1_a_controlled_gait_from_its_own_start_is_pinned() {
    let model = Model::new(manifest().model);
    let terrain = Terrain::flat();
    let c = inertial();
    let summary: Vec<String> = [(189, 3), (175, 5), (280, 2)]
        .iter()
        .map(|&(cell, k)| {
            let mut g = gait_from_walk(cell, k);
            g.commands = linearise(&model, &terrain, &g.walker(), &g.commands, 0.01, 50).commands;
            let track = Track::of(&model, &g);
            let run = |c: Option<&Controller>| {
                run_controlled(&model, &terrain, &track, c, &Plant::default(), g.walker(), 50, true)
            };
            let (open, ctl) = (run(None), run(Some(&c)));
            let max: Vec<String> = (0..5)
                .map(|q| {
                    let m = ctl
                        .deviations
                        .iter()
                        .flatten()
                        .map(|d| d[q].abs())
                        .fold(0.0, f64::max);
                    format!("{}={m:.3}", Quantity::ANGLES[q].name())
                })
                .collect();
            format!(
                "cell {cell} step {k}: open loop {} ({}), controlled {} ({}), {} corrected slices, max |dev| {}",
                open.repeats,
                open.failure.map_or("none".into(), |f| f.name()),
                ctl.repeats,
                ctl.failure.map_or("none".into(), |f| f.name()),
                ctl.corrected_slices,
                max.join(" ")
            )
        })
        .collect();
    expect_test::expect![[r#"
        [
            "cell 189 step 3: open loop 1 (foot-up-at-step-end), controlled 2 (foot-up-at-step-end), 10 corrected slices, max |dev| theta=0.035 psi=0.038 phi=0.024 eta=0.051 zeta=0.043",
            "cell 175 step 5: open loop 1 (foot-up-at-step-end), controlled 2 (foot-up-at-step-end), 7 corrected slices, max |dev| theta=0.010 psi=0.074 phi=0.006 eta=0.024 zeta=0.025",
            "cell 280 step 2: open loop 4 (into-ground), controlled 4 (into-ground), 10 corrected slices, max |dev| theta=0.010 psi=0.017 phi=0.013 eta=0.233 zeta=0.168",
        ]
    "#]].assert_debug_eq(&summary);
}
