//! Ring tubes and rafts in the full model (docs/model.md, "Tubes and
//! rafts"): the inflated tube that folds instead of wedging. The landing
//! against its closed form is a unit test of `sim::inflated` (it needs a
//! wall flatter than a design may draw).

use crate::support::*;
use serde_json::json;
use slidecheck::geometry::{Axis, Design};
use slidecheck::math::G;
use slidecheck::rider::{Rider, TUBE_FRICTION_FACTOR};
use slidecheck::sim::Simulator;
use slidecheck::sim::body::RiderConsts;
use slidecheck::sim::inflated::normal_force_n;
use slidecheck::sim::options::Model;
use slidecheck::sim::rest::rest_pose;
use slidecheck::sim::water::Water;

/// A dry closed chute of `radius`: 40 m of straight at 6° down, a 90° bend
/// of 8 m to the left tilted to keep the slope (by asin(tan 6°)), 20 m of
/// straight; friction `mu` for a body.
fn straight_and_bend(radius: f64, mu: f64) -> Design {
    design(json!({
        "tube_radius_m": radius, "friction": mu, "water_flow_lps": 0,
        "start": {"position_m": [0, 0, 30], "heading_deg": 0, "slope_deg": -6},
        "elements": [
            {"type": "straight", "length_m": 40},
            {"type": "bend", "bend_radius_m": 8, "angle_deg": 90,
             "turn_deg": -(6f64.to_radians().tan().asin().to_degrees())},
            {"type": "straight", "length_m": 20}
        ]
    }))
}

/// The normal forces on `rider` at rest at `s` on `axis` over its weight's
/// part across the wall, `m g cos a`.
fn rest_factor(axis: &Axis, rider: &Rider, model: Model, s: f64) -> f64 {
    let rc = RiderConsts::for_model(rider, model);
    let rest = rest_pose(axis, &rc, s, 0.0).expect("rest pose");
    let mut h = rest.hints;
    let cos_a = (1.0 - axis.frame_at(s).t.z.powi(2)).sqrt();
    normal_force_n(axis, &rc, None, &rest.body, &mut h) / (rider.mass_kg * G * cos_a)
}

#[test]
fn a_ring_in_a_tube_a_tenth_wider_than_itself_rides_without_wedging() {
    // The 1.08 m ring in a tube of 1.188 m. Held rigid on the seed's six
    // spheres it rests on its sides, 49° up the wall: the normal forces are
    // 1.5 times the weight across the wall; its inflated tube held flat
    // (16 samples, no fold) reaches further out and rests higher, 1.75.
    // Folding, its halves turn up about 26° and the rest pose's normal
    // forces are f times it, f = 1.21: its sides still lean on the wall,
    // with the force its crossings' fold moment leaves them (docs/model.md,
    // "Tubes and rafts"). On the straight the ring then slides as a body of f on an
    // incline with air, v² = v_t² + (v0² - v_t²) e^(-2kL), v_t² = g (sin a -
    // f μ' cos a) / k, k = ½ ρ C_d A / m (μ' = μ times the tube's friction
    // factor): its speed 40 m down within 1.5 % (the rest pose's f is for
    // a ring at rest; sliding, friction tilts the ring back a little), its
    // mean normal force there within 3 % of f m g cos a. It reaches the
    // end of the bend and the straight after it, at a speed within 3 % of
    // the same balance ridden along the axis with the bend's centripetal
    // force in the normal force (f times m sqrt((g cos a)² + (v²/R)²)).
    let tube = Rider::preset("tube").expect("tube");
    let ring_width = 1.08;
    let radius = 1.1 * ring_width / 2.0;
    let mu = 0.1;
    let d = straight_and_bend(radius, mu);
    let axis = &d.axis;
    let f = rest_factor(axis, &tube, Model::Full, 5.0);
    let f_rigid = rest_factor(axis, &tube, Model::Seed, 5.0);
    let mut flat = tube.clone();
    flat.inflated.as_mut().expect("inflated").fold_hinges = 0;
    let f_flat = rest_factor(axis, &flat, Model::Full, 5.0);
    eprintln!(
        "normal forces at rest over m g cos a: inflated {f:.3}; the seed's rigid ring {f_rigid:.3}; the inflated ring held flat {f_flat:.3}"
    );
    assert!(f < 1.25, "the inflated ring wedges: f = {f}");
    assert!(f_rigid > 1.4, "the rigid ring: f = {f_rigid}");
    assert!(
        f_flat > f_rigid,
        "held flat, the inflated ring: f = {f_flat}"
    );

    let rc = RiderConsts::for_model(&tube, Model::Full);
    let rest = rest_pose(axis, &rc, 0.0, 1.0).expect("rest pose");
    let water = Water::along(axis, 0.0, 0.5 * tube.wetted_width_m);
    let dt = 0.002;
    let mut sim = Simulator::new(axis, &water, rc, None, dt, rest.body, rest.hints);
    let mu_t = mu * TUBE_FRICTION_FACTOR;
    let a = 6f64.to_radians();
    let k = sim.rider().drag_per_kg;
    let m = tube.mass_kg;
    let (mut sum_n, mut n_steps, mut v40) = (0.0, 0usize, None);
    let mut exit = None;
    for _ in 0..(60.0 / dt) as usize {
        sim.step();
        let s = sim.eval().com.s;
        if (10.0..38.0).contains(&s) {
            let mut h = *sim.hints();
            sum_n += normal_force_n(axis, sim.rider(), None, sim.body(), &mut h);
            n_steps += 1;
        }
        if s >= 40.0 && v40.is_none() {
            v40 = Some(sim.body().linvel.norm());
        }
        if s >= axis.length_m() {
            exit = Some(sim.body().linvel.norm());
            break;
        }
    }
    let mean_n = sum_n / n_steps as f64 / (m * G * a.cos());
    let v_t2 = G * (a.sin() - f * mu_t * a.cos()) / k;
    let v40_want = (v_t2 + (1.0 - v_t2) * (-2.0 * k * 40.0).exp()).sqrt();
    let v40 = v40.expect("reached 40 m");
    // The energy balance along the axis, s by s: gravity's drive, the air,
    // and friction on f times the normal force the path needs.
    let mut v2: f64 = 1.0;
    let ds = 0.001;
    let mut s = 0.0;
    while s < axis.length_m() {
        let t = axis.frame_at(s).t;
        let curv = if (40.0..40.0 + 8.0 * std::f64::consts::FRAC_PI_2).contains(&s) {
            1.0 / 8.0
        } else {
            0.0
        };
        let across = G * (1.0 - t.z * t.z).sqrt();
        let normal = (across * across + (v2 * curv).powi(2)).sqrt();
        v2 += 2.0 * ds * (-G * t.z - f * mu_t * normal - k * v2);
        s += ds;
    }
    let exit = exit.expect("the ring reaches the end");
    let exit_want = v2.sqrt();
    eprintln!(
        "ring in a tube 1.1 x its width: mean normal force on the straight {mean_n:.3} m g cos a (f {f:.3}); at 40 m {v40:.3} m/s (closed form {v40_want:.3}); exit {exit:.3} m/s (energy balance {exit_want:.3})"
    );
    assert!(
        (mean_n / f - 1.0).abs() < 0.03,
        "normal force {mean_n} against f {f}"
    );
    assert!((v40 / v40_want - 1.0).abs() < 0.015, "speed at 40 m");
    assert!((exit / exit_want - 1.0).abs() < 0.03, "exit speed");
}

#[test]
fn a_ring_turned_on_its_seat_folds_as_freely_as_one_facing_down_the_chute() {
    // The ring at rest in a tube 1.1 times its width, then turned about its
    // own axis by psi where it lies, not settled again. Its 16 samples
    // repeat every 22.5 deg, so the tube presses the wall where it did; what
    // turns is the body and the fold lines in it. The ring folds about the
    // line of least stored energy among eight through its centre, every
    // 22.5 deg (sim::inflated::FOLD_LINES): turned by a multiple of that,
    // one of them runs down the chute again and the normal forces are those
    // facing down the chute (1e-6 of them); turned between, the nearest line
    // 11.25 deg off the chute at most, they are higher but below the rigid
    // ring's 1.5 times m g cos a at rest.
    let tube = Rider::preset("tube").expect("tube");
    let d = straight_and_bend(1.1 * 1.08 / 2.0, 0.1);
    let axis = &d.axis;
    let rc = RiderConsts::for_model(&tube, Model::Full);
    let rest = rest_pose(axis, &rc, 5.0, 0.0).expect("rest pose");
    let cos_a = (1.0 - axis.frame_at(5.0).t.z.powi(2)).sqrt();
    let weight = tube.mass_kg * G * cos_a;
    let turned = |psi_deg: f64| {
        let mut body = rest.body;
        let up = nalgebra::Unit::new_normalize(body.rot * slidecheck::geometry::Vec3::z());
        body.rot = nalgebra::UnitQuaternion::from_axis_angle(&up, psi_deg.to_radians()) * body.rot;
        let mut h = rest.hints;
        normal_force_n(axis, &rc, None, &body, &mut h) / weight
    };
    let f0 = turned(0.0);
    for psi in [5.0, 11.25, 22.5, 45.0, 67.5, 90.0, 101.25, 135.0, 180.0] {
        let f = turned(psi);
        eprintln!(
            "ring turned {psi} deg: normal forces {f:.4} m g cos a (facing down the chute {f0:.4})"
        );
        if psi % 22.5 == 0.0 {
            assert!(
                (f / f0 - 1.0).abs() < 1e-6,
                "turned {psi} deg: f {f} against {f0}"
            );
        } else {
            assert!(f < 1.5, "turned {psi} deg: f {f}");
        }
    }
}
