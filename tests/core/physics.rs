//! The physics against closed forms (docs/testing.md, "The physics against
//! closed forms"; the model in docs/model.md). Each test states its closed
//! form, its tolerance and why. Run with `--nocapture` to see the measured
//! errors.

use crate::support::*;
use serde_json::json;
use slidecheck::geometry::Design;
use slidecheck::math::G;
use slidecheck::rider::Rider;
use slidecheck::sim::body::AIR_DENSITY_KG_M3;
use slidecheck::sim::options::Model;
use slidecheck::sim::{self, NoObserver, Outcome, Ride, SimOptions};

/// The geometry factor f of the incline's closed form, derived from the rider
/// and the tube (never tuned): the heel rests on the bottom, the shoulders part
/// way up the round wall at θ = asin(y_s / (R - r)), so their normal forces are
/// 1/cos θ larger than the weight they carry. The weight splits between heel
/// and shoulders by moment balance about the pitch axis, including the
/// moment of the friction forces acting below the centre of mass:
///   V_h + V_s = 1,  V_h (x_h - μ h_h) + V_s (x_s - μ h_s / cos θ) = 0,
/// with h the depth of each contact point below the centre of mass.
/// Then f = V_h + V_s / cos θ (normal force over m g cos a). Each shoulder
/// sinks δ = N / k into the wall, which moves it to θ = asin(y_s / (R - r + δ)):
/// a fixed point, solved by iteration. `cos_a` is the cosine of the slope.
fn incline_factor(rider: &Rider, tube_radius_m: f64, mu: f64, cos_a: f64) -> f64 {
    let r = rider.sphere_radius_m;
    let heel = rider.spheres_m[0];
    let shoulder = rider.spheres_m[1];
    let weight = rider.mass_kg * G * cos_a;
    let mut depth = 0.0;
    let mut f = 1.0;
    for _ in 0..50 {
        let theta = (shoulder[1].abs() / (tube_radius_m - r + depth)).asin();
        let (x_h, h_h) = (heel[0], -heel[2] + r);
        let (x_s, h_s) = (shoulder[0], -shoulder[2] + r * theta.cos());
        let a = x_h - mu * h_h;
        let b = x_s - mu * h_s / theta.cos();
        let v_h = -b / (a - b);
        let v_s = 1.0 - v_h;
        f = v_h + v_s / theta.cos();
        depth = 0.5 * v_s / theta.cos() * weight / rider.stiffness_n_per_m;
    }
    f
}

fn exit_speed(r: &Ride) -> f64 {
    assert_eq!(r.outcome, Outcome::Exited, "the ride should reach the end");
    r.exit_speed_mps.expect("exited rides have an exit speed")
}

#[test]
fn straight_incline_matches_closed_form_with_and_without_friction() {
    // v² = v0² + 2 g L (sin a - f μ cos a). Tolerance 3e-4 of v²: the closed
    // form leaves out the rider's 1° pitch (cos 1° = 0.99985) and the regularised
    // friction's 5e-5 shortfall at 1 m/s; measured errors are below 8e-5
    // (printed with --nocapture).
    for (slope, mu) in [(-10.0f64, 0.0), (-10.0, 0.08), (-20.0, 0.12), (-6.0, 0.05)] {
        let len = 50.0;
        let d = incline(slope, len, mu);
        for preset in ["adult", "child", "heavy"] {
            let rider = Rider::preset(preset).unwrap();
            let o = opts(|o| {
                o.rider = rider.clone();
                o.start_speed_mps = 1.0;
            });
            let v = exit_speed(&ride(&d, &o));
            let a = (-slope).to_radians();
            let f = incline_factor(&rider, 0.5, mu, a.cos());
            let v2 = 1.0 + 2.0 * G * len * (a.sin() - f * mu * a.cos());
            let err = (v * v - v2) / v2;
            eprintln!(
                "incline {slope}° μ={mu} {preset}: f = {f:.4}, v = {v:.4} m/s, closed form {:.4} m/s, v² error {err:+.3e}",
                v2.sqrt()
            );
            assert!(
                err.abs() < 3e-4,
                "{preset} on {slope}° μ={mu}: v² off by {err:.2e}"
            );
        }
    }
}

/// A design like [`incline`] with `water_flow_lps` at its top level.
fn wet_incline(slope_deg: f64, len: f64, friction: f64, flow_lps: f64) -> Design {
    design(json!({
        "tube_radius_m": 0.5, "friction": friction, "water_flow_lps": flow_lps,
        "start": {"position_m": [0, 0, 100], "heading_deg": 0, "slope_deg": slope_deg},
        "elements": [{"type": "straight", "length_m": len}]
    }))
}

/// A preset that touches the wall with the seed's three spheres in the full
/// model too (its other full-model terms kept), so that the seed's incline
/// factor holds.
fn three_sphere(preset: &str) -> Rider {
    let mut r = Rider::preset(preset).unwrap();
    r.full_contact = None;
    r
}

#[test]
fn air_drag_on_a_long_incline_matches_its_closed_form_and_slows_a_child_most() {
    // The full model adds ½ ρ C_d A |v| v at the centre of mass. On a straight
    // incline, with a0 = g (sin a - f μ cos a) and k = ½ ρ C_d A / m,
    //   d(v²)/dx = 2 a0 - 2 k v²,  so  v²(L) = v_t² + (v0² - v_t²) e^(-2 k L),
    // with the terminal speed v_t² = a0 / k. The drag acts at the centre of
    // mass, so it adds no pitch moment and f is the seed's (derived above):
    // the riders touch with the seed's three spheres, and the slide is dry
    // (water_flow_lps 0), so air is the only term the full model adds (the
    // effort of holding position is a couple, and stays near 0 on a straight).
    // Tolerance 3e-4 of v²: the seed's closed-form error (below 8e-5) plus the
    // drag of the 1° pitch the closed form leaves out (measured: below 4e-5). A 2 km slope of 10° brings
    // each preset within 8 % of its terminal speed, where drag matters most.
    let (slope, len, mu) = (-10.0f64, 2000.0, 0.05);
    let d = wet_incline(slope, len, mu, 0.0);
    let a = (-slope).to_radians();
    let mut exits = Vec::new();
    for preset in ["child", "adult", "heavy"] {
        let rider = three_sphere(preset);
        let o = opts(|o| {
            o.model = Model::Full;
            o.rider = rider.clone();
            o.start_speed_mps = 1.0;
        });
        let v = exit_speed(&ride(&d, &o));
        let f = incline_factor(&rider, 0.5, mu, a.cos());
        let a0 = G * (a.sin() - f * mu * a.cos());
        let k = 0.5 * AIR_DENSITY_KG_M3 * rider.drag_area_m2 / rider.mass_kg;
        let vt2 = a0 / k;
        let v2 = vt2 + (1.0 - vt2) * (-2.0 * k * len).exp();
        let err = (v * v - v2) / v2;
        eprintln!(
            "drag on {slope}° μ={mu}, {len} m, {preset}: C_d·A {:.4} m², v = {v:.3} m/s, closed form {:.3} m/s (terminal {:.2}), v² error {err:+.2e}",
            rider.drag_area_m2,
            v2.sqrt(),
            vt2.sqrt()
        );
        assert!(err.abs() < 3e-4, "{preset}: v² off by {err:.2e}");
        // Without air, every preset would leave at about sqrt(v0² + 2 a0 L).
        let seed = exit_speed(&ride(
            &d,
            &opts(|o| {
                o.rider = rider.clone();
                o.start_speed_mps = 1.0;
            }),
        ));
        assert!(v < 0.8 * seed, "{preset}: {v} m/s with air, {seed} without");
        exits.push(v);
    }
    // More drag area per kilogram, lower speed: child < adult < heavy.
    assert!(exits[0] < exits[1] && exits[1] < exits[2], "{exits:?}");
}

#[test]
fn water_on_a_long_uniform_slope_settles_at_mannings_normal_flow() {
    // Manning: V = R^(2/3) S^(1/2) / n, with R = A / P of the wetted part of
    // the circle. For the water to fill the half-arc β = 30° about the
    // bottom of a 0.5 m tube (depth r (1 - cos β) = 6.7 cm): A = r² (β - sin β
    // cos β), P = 2 r β, so the flow is Q = A V. The water enters 40 m up a
    // steep drop (at the drop's normal speed), then runs 400 m down a uniform
    // 2° slope: by its end the energy equation has brought it to the normal
    // flow. Tolerance 1e-3 of V and of the depth: the table's 0.1 m step is
    // first order (measured errors printed).
    use slidecheck::sim::water::{MANNING_N, Water};
    let (r, beta, slope_deg) = (0.5f64, 30f64.to_radians(), 2.0f64);
    let s = slope_deg.to_radians().sin();
    let area = r * r * (beta - beta.sin() * beta.cos());
    let rh = area / (2.0 * r * beta);
    let v = rh.powf(2.0 / 3.0) * s.sqrt() / MANNING_N;
    let q_lps = area * v * 1000.0;
    let d = design(json!({
        "tube_radius_m": r, "water_flow_lps": q_lps,
        "start": {"position_m": [0, 0, 100], "heading_deg": 0, "slope_deg": -30},
        "elements": [
            {"type": "straight", "length_m": 40},
            {"type": "bend", "bend_radius_m": 20, "angle_deg": 28, "turn_deg": 90},
            {"type": "straight", "length_m": 400}
        ]
    }));
    let end = d.axis.tangent_at(d.axis.length_m());
    assert!((end.z + s).abs() < 1e-9, "the chute ends at {slope_deg}°");
    let w = Water::along(&d.axis, 0.0, 0.2);
    let at_top = w.at(20.0);
    let at_end = w.at(d.axis.length_m() - 1.0);
    let (ev, eh) = (
        at_end.speed_mps / v - 1.0,
        at_end.depth_m / (r * (1.0 - beta.cos())) - 1.0,
    );
    eprintln!(
        "Q {q_lps:.1} L/s: on the drop {:.3} m/s, at the end {:.4} m/s and {:.4} m deep; Manning {v:.4} m/s, {:.4} m: errors {ev:+.2e}, {eh:+.2e}",
        at_top.speed_mps,
        at_end.speed_mps,
        at_end.depth_m,
        r * (1.0 - beta.cos())
    );
    assert!(ev.abs() < 1e-3 && eh.abs() < 1e-3, "{ev:e} {eh:e}");
    // On the steep drop the water ran faster and shallower.
    assert!(at_top.speed_mps > 1.5 * v && at_top.depth_m < at_end.depth_m);
}

#[test]
fn water_climbs_the_outer_wall_of_a_bend_by_the_banked_surface_angle() {
    // In a bend the water at speed V feels gravity and V² κ outwards (κ the
    // curvature): its surface lies across their sum in the section's plane,
    // so its deepest point sits up the outer wall by tan φ = V² κ / (g cos a),
    // a the slope (g cos a is gravity's part in the section's plane). The
    // bend is the helix example's (radius R 4.5 m, 3.2 m fall a turn, so
    // c = 3.2 / 2π, tan a = c / R and κ = R / (R² + c²)) with 25 L/s; V is
    // the table's own. Tolerance 5e-3 rad: the spline through the CAD points
    // is not quite the helix (its curvature is within 1 %).
    use slidecheck::sim::water::Water;
    let d = example("helix-points");
    let w = Water::along(&d.axis, 25.0, 0.2);
    let (r, c) = (4.5f64, 3.2 / std::f64::consts::TAU);
    let (cos_a, kappa) = ((r / (r * r + c * c).sqrt()), r / (r * r + c * c));
    let mut worst: f64 = 0.0;
    for s in [30.0, 50.0, 70.0] {
        let at = w.at(s);
        let phi = (at.speed_mps.powi(2) * kappa / (G * cos_a)).atan();
        eprintln!(
            "bend at {s} m: water {:.3} m/s, surface {:.3}° up the wall, closed form {:.3}°",
            at.speed_mps,
            at.bank_rad.abs().to_degrees(),
            phi.to_degrees()
        );
        worst = worst.max((at.bank_rad.abs() - phi).abs());
        assert!(phi > 0.05, "a bend that banks the water");
    }
    assert!(worst < 5e-3, "off by {worst:.2e} rad");
}

#[test]
fn water_carries_a_rider_on_a_near_level_chute_by_the_stream_it_dams() {
    // On a 2° chute with friction 0.04, above the slope's tangent, a dry
    // slide stops the rider: gravity gives g sin a, friction takes f μ g cos a
    // (f the seed's incline factor). A rider slower than the water dams the
    // band of the stream under its width w (sim::blocking): the stream,
    // faster by u = V_w - v, piles against the rider as against a plate
    // across a channel of the band's width b and mean depth h̄, which pushes
    // with ½ ρ g b (h₂² - h_f²), h₂ the surge's depth ((r-1)²(r+1) = 2 r F²,
    // F = u / √(g h̄)) and h_f = h̄ (1 - F/2)² the water left ahead. The band
    // is the part of the surface's width 2c the centred rider covers,
    // b = 2 min(w/2, c), and its area the share of the wetted area A a
    // parabola of the surface gives. The rider settles where the push makes
    // up the difference m D, D = g (f μ cos a - sin a). The water, at its
    // normal flow from the start, is the same all the way: 25 L/s, a body
    // slide's. Tolerance 1 % of the terminal speed: the closed form leaves
    // out the rider's small roll and pitch (measured error printed).
    use slidecheck::sim::blocking::dammed_force_n;
    use slidecheck::sim::water::Water;
    let (slope, len, mu) = (-2.0f64, 200.0, 0.04);
    let a = (-slope).to_radians();
    let d = wet_incline(slope, len, mu, 25.0);
    for preset in ["child", "adult", "heavy"] {
        let mut rider = three_sphere(preset);
        rider.drag_area_m2 = 0.0;
        let w = Water::along(&d.axis, 0.0, 0.5 * rider.wetted_width_m).at(100.0);
        let f = incline_factor(&rider, 0.5, mu, a.cos());
        let dd = G * (f * mu * a.cos() - a.sin());
        assert!(dd > 0.0, "friction beats the slope");
        let c = w.surface_half_width_m;
        let x = (0.5 * rider.wetted_width_m).min(c);
        let share = (2.0 * x - 2.0 * x.powi(3) / (3.0 * c * c)) / (4.0 / 3.0 * c);
        let (band, mean) = (2.0 * x, share * w.area_m2 / (2.0 * x));
        let push = |v: f64| dammed_force_n(band, mean, w.speed_mps - v, rider.body_depth_m);
        let (mut lo, mut hi) = (0.0, w.speed_mps);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if push(mid) > rider.mass_kg * dd {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let vt = lo;
        let wet = opts(|o| {
            o.model = Model::Full;
            o.rider = rider.clone();
            o.start_speed_mps = 0.0;
            o.max_time_s = 600.0;
        });
        let v = exit_speed(&ride(&d, &wet));
        let err = v / vt - 1.0;
        eprintln!(
            "carried on {slope}° μ={mu}, {preset}: water {:.3} m/s, {:.4} m deep, {:.3} m wide, band {band:.3} m; v = {v:.4} m/s, closed form {vt:.4} m/s, error {err:+.2e}",
            w.speed_mps,
            w.depth_m,
            2.0 * c
        );
        assert!(vt > 0.3, "the water carries the rider");
        assert!(err.abs() < 1e-2, "{preset}: off by {err:.2e}");
        // Dry, the same rider stops.
        let dry = wet_incline(slope, len, mu, 0.0);
        let r = ride(&dry, &wet);
        assert_eq!(r.outcome, Outcome::Stalled, "{preset} on the dry chute");
    }
}

#[test]
fn a_60_m_tube_at_2_degrees_carries_every_body_preset_to_its_end() {
    // The full model's own riders and friction (0.06) with the default
    // water (25 L/s): dry, each would stop within a few metres of a 1 m/s
    // start (gravity's 0.34 m/s² against friction's 0.6); the stream they
    // dam carries them to the end (the heavy rider, slowest, in about
    // 110 s: the time limit is raised from its 120 s default for margin).
    let d = design(json!({
        "tube_radius_m": 0.5,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -2},
        "elements": [{"type": "straight", "length_m": 60}]
    }));
    for preset in ["child", "adult", "heavy"] {
        let o = opts(|o| {
            o.model = Model::Full;
            o.rider = Rider::preset(preset).unwrap();
            o.start_speed_mps = 1.0;
            o.max_time_s = 600.0;
        });
        let r = sim::run(&d.axis_for(true), &o, &mut NoObserver).expect("ride");
        eprintln!(
            "60 m at 2°, {preset}: {:?} after {:.1} s at {:.3} m/s",
            r.outcome,
            r.end_t_s,
            r.exit_speed_mps.unwrap_or(0.0)
        );
        assert!(
            exit_speed(&r) > 0.3,
            "{preset} carried at a walking pace or more"
        );
    }
}

#[test]
fn incline_factor_is_the_documented_geometry() {
    // 19.47° for the adult in a 0.5 m tube (docs/testing.md); f about 1.04.
    let adult = Rider::preset("adult").unwrap();
    let theta = (0.15f64 / 0.45).asin().to_degrees();
    assert!((theta - 19.47).abs() < 0.01);
    let f = incline_factor(&adult, 0.5, 0.0, 1.0);
    assert!((f - 1.04).abs() < 2e-3, "f = {f}");
}

/// Distance of the centre of mass from the axis at rest, from the rest pose.
fn rest_offset(d: &Design, rider: &Rider) -> f64 {
    let rc = slidecheck::sim::body::RiderConsts::new(rider);
    let rest = slidecheck::sim::rest::rest_pose(&d.axis, &rc, 1.0, 0.0).expect("rest pose");
    let ap = d.axis.project_global(&rest.body.pos);
    ap.dist
}

#[test]
fn horizontal_bend_g_is_the_banked_equilibrium_on_average() {
    // Entered at v from a level straight, frictionless, the rider climbs the
    // outer wall to tan φ = v² / (g R_c) and swings about it; the centre of mass
    // then runs on a radius R_c = R + ρ sin φ (ρ its distance from the axis), and
    // G = sqrt(1 + (v² / (g R_c))²). We average G and v over the bend after the
    // first half second (the swing period is ~1.2 s and the average is over
    // ~3 of them). Tolerance 3 %: the average of G over a swing is not G at the
    // average angle (second order in the swing amplitude, ~25° here).
    let radius = 8.0;
    let d = design(json!({
        "tube_radius_m": 0.5, "friction": 0.0,
        "start": {"position_m": [0, 0, 0], "heading_deg": 0, "slope_deg": 0},
        "elements": [
            {"type": "straight", "length_m": 12},
            {"type": "bend", "bend_radius_m": radius, "angle_deg": 150, "turn_deg": 0},
            {"type": "straight", "length_m": 5}
        ]
    }));
    let rider = Rider::preset("adult").unwrap();
    let rho = rest_offset(&d, &rider);
    let o = opts(|o| o.start_speed_mps = 6.0);
    let res = simulate(&d, &o);
    let s = &res.series.as_ref().unwrap().0;
    let (bend_from, bend_to) = (12.0, 12.0 + radius * 150f64.to_radians());
    let t_entry = s.t_s[s.s_m.iter().position(|&x| x >= bend_from).unwrap()];
    let idx: Vec<usize> = (0..s.len())
        .filter(|&i| s.t_s[i] > t_entry + 0.5 && s.s_m[i] < bend_to - 0.5)
        .collect();
    assert!(idx.len() > 200, "window too short: {} samples", idx.len());
    let mean = |v: &Vec<f64>| idx.iter().map(|&i| v[i]).sum::<f64>() / idx.len() as f64;
    let (g, v) = (mean(&s.g_filtered), mean(&s.speed_mps));
    let mut phi: f64 = 0.0;
    for _ in 0..50 {
        phi = (v * v / (G * (radius + rho * phi.sin()))).atan();
    }
    let rc = radius + rho * phi.sin();
    let g_eq = (1.0 + (v * v / (G * rc)).powi(2)).sqrt();
    let err = (g - g_eq) / g_eq;
    eprintln!(
        "horizontal bend R={radius} v={v:.3}: mean G {g:.4}, closed form {g_eq:.4} (φ = {:.1}°, ρ = {rho:.3} m), error {err:+.3e}",
        phi.to_degrees()
    );
    assert!(err.abs() < 0.03, "G off by {err:.3e}");
}

#[test]
fn dip_bottom_g_is_cos_slope_plus_centripetal() {
    // A symmetric sag curve of radius R from -10° to +10°: at its bottom the
    // slope is 0 and G = cos 0 + v² / (g (R - ρ)), the centre of mass running ρ
    // inside the axis. Frictionless. Tolerance 2 %: the curvature jump at the
    // joint starts a normal bounce (4.5 Hz, damping ratio 0.3) that the 5 Hz
    // filter and 0.5 s of decay leave at about 1 %.
    let radius = 20.0;
    let d = design(json!({
        "tube_radius_m": 0.5, "friction": 0.0,
        "start": {"position_m": [0, 0, 20], "heading_deg": 30, "slope_deg": -10},
        "elements": [
            {"type": "straight", "length_m": 15},
            {"type": "bend", "bend_radius_m": radius, "angle_deg": 20, "turn_deg": 90},
            {"type": "straight", "length_m": 5}
        ]
    }));
    let rider = Rider::preset("adult").unwrap();
    let rho = rest_offset(&d, &rider);
    let res = simulate(&d, &opts(|_| {}));
    let s = &res.series.as_ref().unwrap().0;
    let bottom = 15.0 + radius * 10f64.to_radians();
    let i = s.s_m.iter().position(|&x| x >= bottom).unwrap();
    let v = s.speed_mps[i];
    let g_closed = 1.0 + v * v / (G * (radius - rho));
    let err = (s.g_filtered[i] - g_closed) / g_closed;
    eprintln!(
        "dip R={radius}: at the bottom v = {v:.3} m/s, G {:.4}, closed form {g_closed:.4}, error {err:+.3e}",
        s.g_filtered[i]
    );
    assert!(err.abs() < 0.02, "G off by {err:.3e}");
}

#[test]
fn vertical_drop_is_free_fall_and_finite_everywhere() {
    // A free-fall start: t vertical from the first point. While in the vertical
    // tube nothing presses the rider to the wall: z = z0 - v0 t - g t² / 2 and
    // G = 0. Tolerance 1 mm over the first 1.5 s (the integrator is exact for
    // constant acceleration up to round-off).
    let d = design(json!({
        "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 40], "heading_deg": 0, "slope_deg": -90},
        "elements": [
            {"type": "straight", "length_m": 20},
            {"type": "bend", "bend_radius_m": 10, "angle_deg": 90, "turn_deg": 90},
            {"type": "straight", "length_m": 20}
        ]
    }));
    let res = simulate(&d, &opts(|_| {}));
    let s = &res.series.as_ref().unwrap().0;
    let z0 = s.z_m[0];
    let mut worst: f64 = 0.0;
    for i in 0..s.len() {
        let t = s.t_s[i];
        if t > 1.5 {
            break;
        }
        let z = z0 - 1.0 * t - 0.5 * G * t * t;
        worst = worst.max((s.z_m[i] - z).abs());
        assert!(s.g[i] < 1e-9, "G {} at t = {t} in free fall", s.g[i]);
    }
    eprintln!("vertical drop: worst |z - z_free_fall| over 1.5 s = {worst:.2e} m");
    assert!(worst < 1e-3);
    assert_eq!(res.summary.outcome, "exited");
    // No NaN or infinity anywhere in the result: non-finite numbers would be
    // written as null, so every series value and summary number must be a number.
    let text = serde_json::to_string(&res).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (name, x) in v["summary"].as_object().unwrap() {
        assert!(!x.is_null(), "summary.{name} is null");
    }
    for (name, col) in v["series"].as_object().unwrap() {
        for x in col.as_array().unwrap() {
            assert!(x.as_f64().is_some_and(f64::is_finite), "{name} has {x}");
        }
    }
}

#[test]
fn energy_is_conserved_without_friction_and_damping() {
    // With μ = 0 and c = 0 every force is conservative: kinetic + potential +
    // spring energy stays constant. Velocity Verlet keeps the error bounded and
    // O(dt²); tolerance 0.1 % of the energy the drop releases (m g Δz), over the
    // whole family tube including its swings. Halving dt must cut the error by
    // at least 3 (second order: 4).
    let d = example("family-tube");
    let mut rider = Rider::preset("adult").unwrap();
    rider.damping_ns_per_m2 = 0.0;
    let release = rider.mass_kg * G * d.axis.drop_m();
    let worst = |dt: f64| {
        let rc = slidecheck::sim::body::RiderConsts::new(&rider);
        let rest = slidecheck::sim::rest::rest_pose(&d.axis, &rc, 0.0, 1.0).unwrap();
        let dry = slidecheck::sim::water::Water::dry();
        let mut sim = slidecheck::sim::Simulator::new(
            &d.axis,
            &dry,
            rc,
            Some(0.0),
            dt,
            rest.body,
            rest.hints,
        );
        let e0 = sim.energy_j();
        let mut worst: f64 = 0.0;
        while sim.eval().com.s < d.axis.length_m() && sim.time_s() < 60.0 {
            sim.step();
            worst = worst.max((sim.energy_j() - e0).abs());
        }
        worst
    };
    let (w1, w2) = (worst(0.002), worst(0.001));
    eprintln!(
        "energy: worst |ΔE| {w1:.3} J at dt 0.002, {w2:.3} J at dt 0.001, of {release:.0} J released ({:.2e})",
        w1 / release
    );
    assert!(w1 / release < 1e-3);
    assert!(w1 / w2 > 3.0, "not second order: {w1} vs {w2}");
}

#[test]
fn damping_and_friction_only_remove_energy() {
    // With the default contact damping and friction the total energy may only
    // fall; it may rise by no more than the conservative integration error
    // (0.1 % of the released energy, as above).
    let d = example("family-tube");
    let rider = Rider::preset("child").unwrap();
    let rc = slidecheck::sim::body::RiderConsts::new(&rider);
    let release = rider.mass_kg * G * d.axis.drop_m();
    let rest = slidecheck::sim::rest::rest_pose(&d.axis, &rc, 0.0, 1.0).unwrap();
    let dry = slidecheck::sim::water::Water::dry();
    let mut sim =
        slidecheck::sim::Simulator::new(&d.axis, &dry, rc, None, 0.002, rest.body, rest.hints);
    let mut low = sim.energy_j();
    let start = low;
    while sim.eval().com.s < d.axis.length_m() && sim.time_s() < 60.0 {
        sim.step();
        let e = sim.energy_j();
        assert!(
            e - low < 1e-3 * release,
            "energy rose by {} J at t = {}",
            e - low,
            sim.time_s()
        );
        low = low.min(e);
    }
    assert!(
        low < start - 0.5 * release,
        "friction should take most of the energy"
    );
}

/// The element axis of `d` sampled every `step_m` as CAD points.
fn as_points(d: &Design, step_m: f64, friction: f64) -> Design {
    let n = (d.axis.length_m() / step_m).ceil() as usize;
    let pts: Vec<[f64; 3]> = (0..=n)
        .map(|i| {
            d.axis
                .point_at(d.axis.length_m() * i as f64 / n as f64)
                .into()
        })
        .collect();
    design(json!({"tube_radius_m": 0.5, "friction": friction, "points": pts}))
}

#[test]
fn the_same_design_as_elements_and_as_points_gives_the_same_ride() {
    // A straight, a 8 m bend and a dip, sampled every 0.25 m: the spline follows
    // the arcs to within ~1e-5 m, but smooths the curvature jumps at the joints
    // over about one point spacing. Tolerances: exit speed and ride time 0.1 %,
    // peak filtered G 1 % (the smoothed jump excites the entry swing a little
    // differently), slide length 0.01 %. Measured: 1e-5, 1e-5, 3e-4, 1e-7.
    let elements = design(json!({
        "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -12},
        "elements": [
            {"type": "straight", "length_m": 12},
            {"type": "bend", "bend_radius_m": 8, "angle_deg": 90, "turn_deg": -10},
            {"type": "straight", "length_m": 10},
            {"type": "bend", "bend_radius_m": 20, "angle_deg": 10, "turn_deg": 90},
            {"type": "straight", "length_m": 8}
        ]
    }));
    let points = as_points(&elements, 0.25, 0.08);
    let o = SimOptions::default();
    let (a, b) = (simulate(&elements, &o), simulate(&points, &o));
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs();
    let (sa, sb) = (&a.summary, &b.summary);
    eprintln!(
        "elements vs points: exit {:.4} / {:.4} m/s, time {:.4} / {:.4} s, max G {:.4} / {:.4}, length {:.5} / {:.5} m",
        sa.exit_speed_mps.unwrap(),
        sb.exit_speed_mps.unwrap(),
        sa.ride_time_s,
        sb.ride_time_s,
        sa.max_g,
        sb.max_g,
        sa.slide_length_m,
        sb.slide_length_m
    );
    assert!(rel(sa.slide_length_m, sb.slide_length_m) < 1e-4);
    assert!(rel(sa.exit_speed_mps.unwrap(), sb.exit_speed_mps.unwrap()) < 1e-3);
    assert!(rel(sa.ride_time_s, sb.ride_time_s) < 1e-3);
    assert!(rel(sa.max_g, sb.max_g) < 0.01);
}

#[test]
fn halving_dt_changes_exit_speed_and_peak_g_within_bounds() {
    // At dt = 0.002 s against 0.001 s: exit speed within 0.02 %, peak filtered
    // G within 0.2 %, ride time within 0.01 % (measured 4e-5, 2.4e-4, 5e-6 on the
    // family tube); and the change shrinks again from 0.001 to 0.0005
    // (convergence).
    let d = example("family-tube");
    let at = |dt: f64| simulate(&d, &opts(|o| o.dt_s = dt)).summary;
    let (s1, s2, s3) = (at(0.002), at(0.001), at(0.0005));
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    let dv12 = rel(s1.exit_speed_mps.unwrap(), s2.exit_speed_mps.unwrap());
    let dv23 = rel(s2.exit_speed_mps.unwrap(), s3.exit_speed_mps.unwrap());
    let dg12 = rel(s1.max_g, s2.max_g);
    let dg23 = rel(s2.max_g, s3.max_g);
    let dt12 = rel(s1.ride_time_s, s2.ride_time_s);
    eprintln!(
        "dt halving: exit speed {dv12:.2e} then {dv23:.2e}; peak G {dg12:.2e} then {dg23:.2e}; ride time {dt12:.2e}"
    );
    assert!(dv12 < 2e-4 && dg12 < 2e-3 && dt12 < 1e-4);
    assert!(dv23 < dv12 && dg23 <= dg12.max(1e-4));
}

#[test]
fn the_same_input_gives_the_same_bytes() {
    let d = example("half-pipe");
    let o = opts(|o| o.rider = Rider::preset("heavy").unwrap());
    let a = serde_json::to_string(&simulate(&d, &o)).unwrap();
    let b = serde_json::to_string(&simulate(&d, &o)).unwrap();
    assert_eq!(a, b);
    assert!(a.len() > 10_000);
}

#[test]
fn the_energy_budget_balances_and_friction_takes_what_the_closed_form_says() {
    // The full model's budget: released potential + start kinetic = end
    // kinetic + losses to air, water and friction (the last the rest of the
    // balance, docs/contract.md). On a dry 10° incline of 200 m the friction
    // force is f μ m g cos a (the seed's incline factor), so friction takes
    // f μ m g cos a · L; the air takes the rest of what the closed form of the
    // air test leaves. Without friction (μ 0) friction takes nothing but the
    // contacts' spring and damping energy: under 1 J of the 25.6 kJ released
    // (measured: 0.00 J; with μ 0.08, 12,036.85 J against 12,036.19 J).
    // Tolerance 5e-3 of the friction loss: the closed form's v² error (3e-4)
    // and the rider's 1° pitch.
    let (slope, len) = (-10.0f64, 200.0);
    let a = (-slope).to_radians();
    for mu in [0.0, 0.08] {
        let d = wet_incline(slope, len, mu, 0.0);
        let rider = three_sphere("adult");
        let o = opts(|o| {
            o.model = Model::Full;
            o.rider = rider.clone();
            o.start_speed_mps = 1.0;
        });
        let res = simulate(&d, &o);
        let e = res.summary.energy.clone().expect("the full model's budget");
        let balance = e.start_kinetic_j + e.released_potential_j
            - (e.end_kinetic_j + e.loss_air_j + e.loss_water_j + e.loss_friction_j);
        let f = incline_factor(&rider, 0.5, mu, a.cos());
        let want = f * mu * rider.mass_kg * G * a.cos() * len;
        eprintln!(
            "budget, 10° μ={mu}: released {:.1} J, end kinetic {:.1}, air {:.1}, water {:.1}, friction {:.2} (closed form {want:.2}), balance {balance:.1e}",
            e.released_potential_j,
            e.end_kinetic_j,
            e.loss_air_j,
            e.loss_water_j,
            e.loss_friction_j
        );
        assert!(balance.abs() < 1e-6, "the budget closes");
        assert_eq!(e.loss_water_j, 0.0, "dry");
        assert!(e.loss_air_j > 0.0);
        if mu == 0.0 {
            assert!(e.loss_friction_j.abs() < 1.0, "{}", e.loss_friction_j);
        } else {
            let err = e.loss_friction_j / want - 1.0;
            assert!(
                err.abs() < 5e-3,
                "friction took {} J, closed form {want} J",
                e.loss_friction_j
            );
        }
    }
}
