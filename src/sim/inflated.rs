//! The full model's inflated vehicles (docs/model.md, "Tubes and rafts"): a
//! ring tube, a double tube or a raft touches the wall with its tube, a
//! membrane at the inflation pressure, where the seed model's rigid ring
//! touches with six or seven spheres.
//!
//! # The ring, sampled
//! A torus is the sweep of its cross-section, a circle of radius `a`, along
//! its core circle: the union of the spheres of radius `a` centred on the
//! core. So a sphere of radius `a` centred on the core at one azimuth reaches
//! exactly as deep into the wall as the tube does there, and sampling the
//! core at `n` azimuths gives the tube's penetration `u` at each. Each sample
//! stands for `ℓ = 2π R₀ / n` of the ring (the midpoint rule along it).
//!
//! # The force of a membrane
//! A membrane carries no load across its surface but its pressure: where the
//! tube is pressed flat on the wall the wall takes `p` over the patch, so a
//! sample pushes with `p ℓ w`, `w` the width of the flattened patch across
//! the tube. A circle of radius `a` pressed by `u` into a plane is cut along
//! a chord of `2 sqrt(2 a u - u²)`, `2 sqrt(2 a u)` while `u ≪ a`:
//!
//! `N = K √u`, `K = 2 p ℓ sqrt(2 a)` (N/m^½).
//!
//! The force grows with the square root of the penetration: it is not linear
//! in `u`, and its stiffness `dN/du = K / (2 √u)` falls as the patch widens.
//! In the seed's penalty form `k·u + c·u·du/dt` it is a stiffness `k(u) = K /
//! √u` that depends on `u`. The damping is Hunt and Crossley's, the same
//! factor times the speed into the wall: `N = K √u (1 + χ du/dt)` (module
//! docs of [`crate::rider`], "Tubes and rafts", for `χ`): it vanishes at
//! touch-down like the seed's `c·u·du/dt`, and a landing's rebound follows
//! from `χ` and the landing speed alone (tests below).
//!
//! # The fold
//! A ring pressed into a tube not much wider than itself cannot lie flat: its
//! sides reach the round wall far up, where the wall pushes them inwards
//! more than up, and the normal forces add up to well over the weight (the
//! wedge; the more samples round a rigid ring, the worse, as its sides reach
//! out further than six spheres do). A tube is an inflated beam: it bends
//! until its wall wrinkles, then folds. The ring folds like a taco about the
//! line through its front and back, where the rider sits on it (thighs over
//! the front, back against the rear): each half, left and right, turns up
//! about that line (body x through the ring's centre; below, how the line
//! is chosen) against the moment of its two crossings of the line. An inflated tube of radius `a` carries the
//! end thrust `p π a²` of its pressure as tension in its wall, `p a / 2` per
//! unit of its circumference; bending adds `M / (π a²)` to it on one side
//! and takes it off the other, so the wall wrinkles at `M_w = π p a³ / 2`
//! (and the tube folds flat at `π p a³`, all the thrust on one line): Comer
//! and Levy (1963). Each half's fold `β` balances the virtual work of the
//! wall's springs on it against its crossings' moment `M(β) = m M_w β /
//! sqrt(β² + β_e²)` (`m` crossings), which rises over the elastic range
//! `β_e` and holds at `m M_w` beyond. The ring's halves are massless: they
//! take the fold the springs give them at every evaluation, where the
//! springs' and the crossings' energy is least, so the fold neither takes
//! energy from the ride nor gives it any (tests below: the budget closes to
//! 1e-3). The damping is left out of the fold's balance for that reason,
//! and the friction's moment too; both act on the rigid body at the folded
//! samples, with the rigid body's velocity there.
//!
//! The fold is solved with each sample's wall taken as the cylinder about
//! the chute's tangent at the centre of mass through its unfolded nearest
//! axis point (the fold moves the sample across the chute); a folded
//! sample's wall is then found again where it is, so its force is the exact
//! distance's.
//!
//! The fold line is not fixed: a ring turned on the chute folds about the
//! line that runs down the chute, where folding frees its sides, not about
//! its seat line, whose crossings then press the walls. It is chosen among
//! [`FOLD_LINES`] lines through the ring's centre, fixed in the body, as
//! the one whose fold stores the least energy. A line that turned with the
//! chute's tangent would follow the chute exactly, but its energy would
//! depend on the pose through the line, a force no sample's spring gives:
//! the ride gained or lost some 4 % of the energy released down a
//! frictionless chute. The least of fixed lines' energies keeps the force
//! each sample's spring gives, and the budget closes (tests below); where
//! the best line changes, the energy is continuous and the force steps.
//!
//! The hull at the centre of mass keeps the rider's own law (`rider`, "The
//! body hull"): it is the person, not the tube.

use super::body::{Body, RiderConsts};
use super::contact::{self, Eval, FRICTION_REG_MPS, Hints};
use crate::geometry::{Axis, AxisPoint, Hint, Vec3};
use crate::rider::{Inflated, MAX_SAMPLES, MAX_SPHERES};
use std::f64::consts::PI;

/// The fold lines a ring may fold about, evenly turned round its centre
/// (module docs, "The fold"): eight, every 22.5°, a line of the ring's 16
/// samples' symmetry; a ring turned between two lies at most 11.25° off.
pub const FOLD_LINES: usize = 8;
/// The furthest a half folds either way (rad): 69°, past any fold a round
/// tube asks for.
const MAX_FOLD_RAD: f64 = 1.2;
/// Fold angles are solved to this (rad): a sample moves by under 1e-10 m.
const FOLD_TOL_RAD: f64 = 1e-10;
/// The first step of the search for a fold from the last one (rad): a
/// half folds by less than this in a step but at a hard landing.
const FOLD_STEP_RAD: f64 = 0.01;

/// An inflated vehicle's contact in the form the hot loop uses.
#[derive(Debug, Clone, Copy)]
pub struct InflatedConsts {
    /// The samples of the tube's core, body frame, from the centre of mass (m).
    pub samples: [Vec3; MAX_SAMPLES],
    pub n: usize,
    /// The tube's cross-section radius `a` (m).
    pub radius_m: f64,
    /// `K = 2 p ℓ sqrt(2 a)` of one sample (N/m^½).
    pub k: f64,
    /// Hunt and Crossley's `χ` (s/m).
    pub chi: f64,
    /// Most moment a half's crossings hold (N·m), `m π p a³ / 2`; 0 for a
    /// vehicle that does not fold.
    pub fold_moment_nm: f64,
    /// The fold's elastic range `β_e` (rad).
    pub fold_elastic_rad: f64,
    /// A point of the fold line, body frame (m): the ring's centre.
    pub centre: Vec3,
}

impl InflatedConsts {
    pub fn new(inf: &Inflated) -> Self {
        let mut samples = [Vec3::zeros(); MAX_SAMPLES];
        let n = inf.samples_m.len().min(MAX_SAMPLES);
        for (slot, p) in samples.iter_mut().zip(&inf.samples_m) {
            *slot = Vec3::from(*p);
        }
        let p = inf.pressure_kpa * 1e3;
        let a = inf.tube_radius_m;
        Self {
            samples,
            n,
            radius_m: a,
            k: 2.0 * p * inf.patch_length_m * (2.0 * a).sqrt(),
            chi: inf.damping_s_per_m,
            fold_moment_nm: f64::from(inf.fold_hinges) * PI * p * a.powi(3) / 2.0,
            fold_elastic_rad: inf.fold_elastic_rad,
            centre: Vec3::from(inf.fold_centre_m),
        }
    }

    pub fn samples(&self) -> &[Vec3] {
        &self.samples[..self.n]
    }

    /// The moment a half's crossings hold at fold `beta` (N·m).
    fn hinge(&self, beta: f64) -> f64 {
        self.fold_moment_nm * beta / beta.hypot(self.fold_elastic_rad)
    }

    /// The energy stored in a half folded by `beta` (J): the integral of
    /// [`InflatedConsts::hinge`].
    fn hinge_energy(&self, beta: f64) -> f64 {
        self.fold_moment_nm * (beta.hypot(self.fold_elastic_rad) - self.fold_elastic_rad)
    }
}

/// One sample's wall, found at its unfolded place.
#[derive(Debug, Clone, Copy, Default)]
struct Wall {
    /// The unfolded centre, from the centre of mass (world frame, m).
    arm0: Vec3,
    /// From its nearest axis point to the unfolded centre (m).
    w0: Vec3,
    /// The tube radius there (m) and the friction coefficient.
    tube: f64,
    mu: f64,
    /// An open section's up direction and the cosine of its open angle: no
    /// wall where `-out · up` is below it (-2 in a closed tube).
    up: Vec3,
    rim_cos: f64,
    /// The sample's coordinates across the fold line (body y) and up from
    /// it (body z), from the ring's centre (m), and which half it is in (1
    /// left, -1 right, 0 on the line or not folding).
    across: f64,
    height: f64,
    half: i8,
}

impl Wall {
    /// Finds the wall of a sample whose centre lies at `shift` from its
    /// unfolded place: its nearest axis point searched from `hint`, and
    /// there the tube, the friction and an open section's rim; `w0` then
    /// holds the way from the axis to the unfolded centre that makes the
    /// shifted centre's exact. The segment found, for the next hint.
    fn find(
        &mut self,
        axis: &Axis,
        rc: &RiderConsts,
        friction: Option<f64>,
        pos: &Vec3,
        hint: Hint,
    ) -> Hint {
        self.find_shifted(
            axis,
            rc,
            friction,
            pos,
            &Vec3::zeros(),
            &Vec3::zeros(),
            hint,
        )
    }

    /// [`Wall::find`] for the centre moved by `shift`, whose part across the
    /// chute (what the fold's distance adds to `w0`) is `across`.
    #[allow(clippy::too_many_arguments)]
    fn find_shifted(
        &mut self,
        axis: &Axis,
        rc: &RiderConsts,
        friction: Option<f64>,
        pos: &Vec3,
        shift: &Vec3,
        across: &Vec3,
        hint: Hint,
    ) -> Hint {
        let q = pos + self.arm0 + shift;
        let ap = axis.project(&q, hint);
        let sec = axis.section_at_point(&ap);
        (self.up, self.rim_cos) = if sec.is_open() {
            (axis.frame_at_point(&ap).u, sec.open_angle_rad.cos())
        } else {
            (Vec3::zeros(), -2.0)
        };
        self.w0 = q - ap.point - across;
        self.tube = sec.tube_radius_m;
        self.mu = friction.unwrap_or(sec.friction) * rc.friction_factor;
        Hint(ap.seg)
    }
}

/// What one evaluation found, besides the accelerations.
#[derive(Debug, Clone, Copy, Default)]
pub struct Report {
    /// The sum of the tube's normal forces (N).
    pub normal_n: f64,
    /// The energy stored in the tube's patches and folds, and the hull's (J).
    pub spring_j: f64,
    /// Each half's fold (rad, up positive): the left half (body +y), then
    /// the right.
    pub fold_rad: [f64; 2],
    /// The power of the tube's friction and damping on the rider (W, at
    /// most 0): what leaves the budget other than through the air and water.
    pub dissipated_w: f64,
}

/// Where one sample reaches into the wall.
struct Reach {
    /// How deep (m), and the outward normal.
    u: f64,
    out: Vec3,
    /// Its centre's move with the fold (world frame, m).
    delta: Vec3,
    /// The rate of its distance from the axis with its half's fold (m/rad):
    /// the fold's lever.
    spread: f64,
}

/// One sample's normal force, its spring's part, where it acts and how fast
/// that point moves.
struct Push {
    normal: f64,
    elastic: f64,
    lever: Vec3,
    v: Vec3,
}

/// The state every sample's force reads: the body, its angular velocity
/// (world frame), the chute's tangent at the centre of mass, and the body's
/// y and z axes (world frame).
struct Ctx<'a> {
    inf: &'a InflatedConsts,
    body: &'a Body,
    w: Vec3,
    t: Vec3,
    g: Vec3,
    z: Vec3,
}

impl Ctx<'_> {
    /// Where the sample on `wall` reaches into the wall, its half folded by
    /// the angle of cosine `c` and sine `s`; `None` when it does not.
    #[inline]
    fn reach(&self, wall: &Wall, c: f64, s: f64) -> Option<Reach> {
        let a = self.inf.radius_m;
        let (y, h) = (wall.across, wall.height);
        let sign = f64::from(wall.half);
        let delta = self.displacement(wall, c, s);
        let w = wall.w0 + self.across_chute(&delta);
        let d = w.norm();
        let u = d + a - wall.tube;
        if u <= 0.0 || d <= 0.0 {
            return None;
        }
        let out = w * (1.0 / d);
        if -out.dot(&wall.up) < wall.rim_cos {
            return None;
        }
        // How fast the distance from the axis grows as the half folds up.
        let rate = self.g * (-y * s - sign * h * c) + self.z * (sign * y * c - h * s);
        let spread = out.dot(&self.across_chute(&rate));
        Some(Reach {
            u,
            out,
            delta,
            spread,
        })
    }

    /// The normal force of a sample that reaches into the wall as `r` says,
    /// with its damping; `None` when the damping would pull.
    #[inline]
    fn push(&self, wall: &Wall, r: &Reach) -> Option<Push> {
        let lever = wall.arm0 + r.delta + r.out * self.inf.radius_m;
        let v = self.body.linvel + self.w.cross(&lever);
        let elastic = self.inf.k * r.u.sqrt();
        let normal = elastic * (1.0 + self.inf.chi * r.out.dot(&v));
        (normal > 0.0).then_some(Push {
            normal,
            elastic,
            lever,
            v,
        })
    }

    /// How far the sample on `wall` moves as its half folds by the angle of
    /// cosine `c` and sine `s`: turned about the fold line, up for either
    /// half (world frame, m).
    #[inline]
    fn displacement(&self, wall: &Wall, c: f64, s: f64) -> Vec3 {
        let (y, h) = (wall.across, wall.height);
        let sign = f64::from(wall.half);
        let (y1, h1) = (y * c - sign * h * s, sign * y * s + h * c);
        self.g * (y1 - y) + self.z * (h1 - h)
    }

    /// `v` less its part along the chute's tangent.
    #[inline]
    fn across_chute(&self, v: &Vec3) -> Vec3 {
        v - self.t * self.t.dot(v)
    }

    /// The moment folding `half` up that the wall's springs exert (their
    /// virtual work per radian of fold), less the crossings' moment, at fold
    /// `beta`. The damping is left out: the fold is where the springs'
    /// energy is least, so it takes no energy from the ride and gives none.
    fn imbalance(&self, walls: &[Wall], half: i8, beta: f64) -> f64 {
        let (s, c) = beta.sin_cos();
        let mut m = 0.0;
        for wall in walls.iter().filter(|w| w.half == half) {
            if let Some(r) = self.reach(wall, c, s) {
                m -= self.inf.k * r.u.sqrt() * r.spread;
            }
        }
        m - self.inf.hinge(beta)
    }

    /// The energy stored in the samples' patches and the crossings with the
    /// halves folded by `fold` (J), each sample's wall as
    /// [`Ctx::imbalance`] takes it.
    fn stored_energy(&self, walls: &[Wall], fold: [f64; 2]) -> f64 {
        let trig = fold.map(|b| b.sin_cos());
        let mut e: f64 = fold.iter().map(|&b| self.inf.hinge_energy(b)).sum();
        for wall in walls {
            let (s, c) = match wall.half {
                1 => trig[0],
                -1 => trig[1],
                _ => (0.0, 1.0),
            };
            if let Some(r) = self.reach(wall, c, s) {
                e += 2.0 / 3.0 * self.inf.k * r.u * r.u.sqrt();
            }
        }
        e
    }

    /// The fold of `half` at which the wall's moment and the crossings'
    /// balance, searched from `guess` (the last evaluation's): the imbalance
    /// falls as the half folds away from the wall that pushes it, so the
    /// search steps from the guess the way it points, four times further
    /// each time, until the sign changes, and the Illinois method closes
    /// in; at [`MAX_FOLD_RAD`] either way the half stays, even unbalanced.
    fn fold(&self, walls: &[Wall], half: i8, guess: f64) -> f64 {
        let x0 = guess.clamp(-MAX_FOLD_RAD, MAX_FOLD_RAD);
        let g0 = self.imbalance(walls, half, x0);
        if g0 == 0.0 {
            return x0;
        }
        let up = g0 > 0.0;
        let (mut a, mut step) = (x0, FOLD_STEP_RAD);
        let (b, gb) = loop {
            let b = if up { a + step } else { a - step }.clamp(-MAX_FOLD_RAD, MAX_FOLD_RAD);
            let gb = self.imbalance(walls, half, b);
            if gb == 0.0 || (gb > 0.0) != up {
                break (b, gb);
            }
            if b.abs() >= MAX_FOLD_RAD {
                return b;
            }
            a = b;
            step *= 4.0;
        };
        if gb == 0.0 {
            return b;
        }
        let ga = self.imbalance(walls, half, a);
        let (mut lo, mut hi, mut glo, mut ghi) = if up { (a, b, ga, gb) } else { (b, a, gb, ga) };
        let mut kept = 0;
        let mut x = 0.5 * (lo + hi);
        for _ in 0..60 {
            x = (lo * ghi - hi * glo) / (ghi - glo);
            if !(x > lo && x < hi) {
                x = 0.5 * (lo + hi);
            }
            let gx = self.imbalance(walls, half, x);
            if gx == 0.0 {
                break;
            }
            if gx > 0.0 {
                lo = x;
                glo = gx;
                if kept == 1 {
                    ghi *= 0.5;
                }
                kept = 1;
            } else {
                hi = x;
                ghi = gx;
                if kept == -1 {
                    glo *= 0.5;
                }
                kept = -1;
            }
            if hi - lo < FOLD_TOL_RAD {
                break;
            }
        }
        x
    }
}

/// A fold line tried: the energy its fold stores, the line, the samples'
/// walls across it and the halves' folds.
type LineChoice = (f64, usize, [Wall; MAX_SAMPLES], [f64; 2]);

/// Forces and accelerations of an inflated vehicle (module docs): its
/// samples projected from `hints` (updated), each half's fold solved, the
/// hull at the centre of mass.
#[inline(never)]
pub fn evaluate(
    axis: &Axis,
    rc: &RiderConsts,
    inf: &InflatedConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> Eval {
    contacts(axis, rc, inf, friction, body, hints).0
}

/// [`evaluate`] with what it found besides (the normal forces, the stored
/// energy, the folds).
pub fn contacts(
    axis: &Axis,
    rc: &RiderConsts,
    inf: &InflatedConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> (Eval, Report) {
    let rm = body.rot.to_rotation_matrix();
    let w = rm * body.angvel;
    let com = axis.project(&body.pos, hints.0[MAX_SPHERES - 1]);
    hints.0[MAX_SPHERES - 1] = Hint(com.seg);
    let t = axis.frame_at_point(&com).t;
    let folds = inf.fold_moment_nm > 0.0;
    let mut walls = [Wall::default(); MAX_SAMPLES];
    for (i, (wall, p)) in walls.iter_mut().zip(inf.samples()).enumerate() {
        let rel = p - inf.centre;
        *wall = Wall {
            arm0: rm * p,
            height: rel.z,
            ..Wall::default()
        };
        hints.1[i] = wall.find(axis, rc, friction, &body.pos, hints.1[i]);
    }
    let z = rm * Vec3::z();
    // The state a sample's force reads, with `across` the body's direction
    // across the fold line.
    let ctx = |across: Vec3| Ctx {
        inf,
        body,
        w,
        t,
        g: rm * across,
        z,
    };
    // Across fold line `line`, in the ring's plane (body frame).
    let across = |line: usize| {
        let (sin_phi, cos_phi) = (PI * line as f64 / FOLD_LINES as f64).sin_cos();
        Vec3::new(-sin_phi, cos_phi, 0.0)
    };
    // The fold line of least stored energy among FOLD_LINES through the
    // ring's centre (module docs, "The fold"); the first, body x, when the
    // ring does not fold or nothing presses it.
    let mut best: Option<LineChoice> = None;
    // Nothing folds where no sample reaches the wall unfolded: a fold can
    // only press a half into it, which stores energy. Otherwise the lines
    // are searched from the last one chosen to its neighbours, on either
    // side, while the energy falls: the energy over the lines has one
    // valley (the line down the chute), so this finds its least.
    let pressed = folds && {
        let cx = ctx(Vec3::y());
        walls[..inf.n]
            .iter()
            .any(|wall| cx.reach(wall, 1.0, 0.0).is_some())
    };
    if folds && !pressed {
        hints.2 = [0.0; 2 * FOLD_LINES];
    }
    let mut try_line = |line: usize, best: &mut Option<LineChoice>| -> f64 {
        let across_dir = across(line);
        let mut ws = walls;
        for (wall, p) in ws.iter_mut().zip(inf.samples()) {
            let y = (p - inf.centre).dot(&across_dir);
            wall.across = y;
            wall.half = if !folds || y.abs() < 1e-9 {
                0
            } else if y > 0.0 {
                1
            } else {
                -1
            };
        }
        let cx = ctx(across_dir);
        let ws_n = &ws[..inf.n];
        let fold = if pressed {
            [
                cx.fold(ws_n, 1, hints.2[2 * line]),
                cx.fold(ws_n, -1, hints.2[2 * line + 1]),
            ]
        } else {
            [0.0, 0.0]
        };
        hints.2[2 * line] = fold[0];
        hints.2[2 * line + 1] = fold[1];
        let energy = if pressed {
            cx.stored_energy(ws_n, fold)
        } else {
            0.0
        };
        if best.as_ref().is_none_or(|b| energy < b.0) {
            *best = Some((energy, line, ws, fold));
        }
        energy
    };
    if pressed {
        let first = hints.3 % FOLD_LINES;
        let e0 = try_line(first, &mut best);
        for dir in [1, FOLD_LINES - 1] {
            let mut last = e0;
            let mut line = first;
            for _ in 0..FOLD_LINES / 2 {
                line = (line + dir) % FOLD_LINES;
                let e = try_line(line, &mut best);
                if e >= last {
                    break;
                }
                last = e;
            }
        }
    } else {
        try_line(0, &mut best);
    }
    let (_, line, walls, fold) = best.expect("one fold line at least");
    hints.3 = line;
    let walls = &walls[..inf.n];
    let cx = ctx(across(line));
    let trig = fold.map(|b| b.sin_cos());
    let mut report = Report {
        fold_rad: fold,
        ..Report::default()
    };
    let (mut force, mut torque, mut contacts) = (Vec3::zeros(), Vec3::zeros(), 0u8);
    for (i, wall) in walls.iter().enumerate() {
        let (s, c) = match wall.half {
            1 => trig[0],
            -1 => trig[1],
            _ => (0.0, 1.0),
        };
        // A folded sample's wall found again where it is, so that the force
        // is the exact distance's, whatever the axis' curvature.
        let mut wall = *wall;
        if s != 0.0 {
            let shift = cx.displacement(&wall, c, s);
            let across = cx.across_chute(&shift);
            wall.find_shifted(axis, rc, friction, &body.pos, &shift, &across, hints.1[i]);
        }
        let Some(r) = cx.reach(&wall, c, s) else {
            continue;
        };
        let Some(p) = cx.push(&wall, &r) else {
            continue;
        };
        let out = r.out;
        let v_t = p.v - out * out.dot(&p.v);
        let f_t = v_t
            * (-wall.mu * p.normal
                / (v_t.norm_squared() + FRICTION_REG_MPS * FRICTION_REG_MPS).sqrt());
        let f = f_t - out * p.normal;
        force += f;
        torque += p.lever.cross(&f);
        contacts = contacts.saturating_add(1);
        report.normal_n += p.normal;
        report.dissipated_w += f_t.dot(&p.v) - (p.normal - p.elastic) * out.dot(&p.v);
        report.spring_j += 2.0 / 3.0 * p.elastic * r.u;
    }
    report.spring_j += fold.iter().map(|&b| inf.hinge_energy(b)).sum::<f64>();
    if rc.hull_radius_m > 0.0 {
        if let Some(c) = contact::contact_force(
            axis,
            rc,
            friction,
            body,
            &w,
            &Vec3::zeros(),
            rc.hull_radius_m,
            &com,
        ) {
            force += c.force;
            torque += c.lever.cross(&c.force);
            contacts = contacts.saturating_add(1);
        }
        report.spring_j += hull_energy(axis, rc, body, &com);
    }
    let e = contact::accelerations(rc, body, &rm, force, torque, contacts, com);
    (e, report)
}

/// The hull's spring energy `½ k u²` (J), the centre of mass projected at `com`.
fn hull_energy(axis: &Axis, rc: &RiderConsts, body: &Body, com: &AxisPoint) -> f64 {
    let sec = axis.section_at_point(com);
    let u = com.dist + rc.hull_radius_m - sec.tube_radius_m;
    if u <= 0.0 || com.dist <= 0.0 {
        return 0.0;
    }
    let out = (body.pos - com.point) / com.dist;
    if sec.is_open() && contact::above_rim(axis, com, &out, sec.open_angle_rad) {
        return 0.0;
    }
    0.5 * rc.k * u * u
}

/// The sum of the normal forces on `body` (N): an inflated vehicle's tube's,
/// or the spheres' and the hull's (each the push along its outward normal).
pub fn normal_force_n(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> f64 {
    if let Some(inf) = &rc.inflated {
        return contacts(axis, rc, inf, friction, body, hints).1.normal_n;
    }
    let rm = body.rot.to_rotation_matrix();
    let w = rm * body.angvel;
    let com = axis.project(&body.pos, hints.0[MAX_SPHERES - 1]);
    let zones = rc
        .spheres()
        .iter()
        .enumerate()
        .map(|(i, p)| (rm * p, rc.sphere_radius_m, hints.0[i]))
        .chain((rc.hull_radius_m > 0.0).then_some((
            Vec3::zeros(),
            rc.hull_radius_m,
            Hint(com.seg),
        )));
    let mut sum = 0.0;
    for (arm, r, hint) in zones {
        let ap = axis.project(&(body.pos + arm), hint);
        if let Some(c) = contact::contact_force(axis, rc, friction, body, &w, &arm, r, &ap) {
            let out = (body.pos + arm - ap.point) / ap.dist;
            sum -= c.force.dot(&out);
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;
    use crate::rider::{INFLATED_DAMPING_S_PER_M, Rider};
    use crate::sim::Simulator;
    use crate::sim::options::Model;
    use crate::sim::water::Water;
    use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

    /// A level straight along x at 50 m, its tube of `radius` (beyond the
    /// designs' 5 m: built here), without friction.
    fn wide_straight(radius: f64) -> Axis {
        let j = r#"{"name": "s", "tube_radius_m": 5, "friction": 0,
            "start": {"position_m": [0, 0, 50], "heading_deg": 0, "slope_deg": 0},
            "elements": [{"type": "straight", "length_m": 100}]}"#;
        let a = Design::from_json_str(j).expect("design").axis;
        let real = a.segs[1..a.segs.len() - 1].to_vec();
        let mut spans = a.spans.clone();
        for sp in &mut spans {
            sp.section.tube_radius_m = radius;
        }
        Axis::new(real, spans)
    }

    /// What a landing of `chi` at `v0` gives in closed form and in the ride.
    struct Landing {
        peak_n: f64,
        contact_s: f64,
        rebound_mps: f64,
    }

    /// Hunt and Crossley's impact of `m ü = -K u^½ (1 + χ u̇)` at `v0`
    /// (no other force), in closed form: its first integral
    /// `m (χ v - ln(1 + χ v)) / χ² + (2/3) K u^(3/2) = m E₀ / χ²` gives the
    /// rebound speed (where `u` is 0 again: `χ v_r - ln(1 + χ v_r) = E₀`)
    /// and the force along the bounce; the time is `∫ du / v` over it, the
    /// first integral's `dt = -(m / K) dv / ((1 + χ v) u(v)^½)`, summed by
    /// Simpson's rule in `v = v_end (1 - x³)` (which takes the ends'
    /// `u^½ ∝ (v_end - v)^⅓` away). For `χ = 0`: `u_m^(3/2) = 3 m v0² / 4K`,
    /// peak `K u_m^½`, rebound `-v0`, time `2 (u_m / v0) (2/3) B(2/3, ½)`.
    fn closed_form(m: f64, k: f64, chi: f64, v0: f64) -> Landing {
        let e = |v: f64| chi * v - (chi * v).ln_1p();
        // u^(3/2) along the bounce, at speed v (into the wall).
        let u32 = |v: f64| {
            if chi == 0.0 {
                0.75 * m * (v0 * v0 - v * v) / k
            } else {
                1.5 * m / (k * chi * chi) * (e(v0) - e(v))
            }
        };
        let rebound = if chi == 0.0 {
            -v0
        } else {
            let (mut lo, mut hi) = (-1.0 / chi + 1e-15, 0.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if e(mid) > e(v0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let force = |v: f64| k * u32(v).max(0.0).cbrt() * (1.0 + chi * v);
        let peak = (0..=200_000)
            .map(|i| force(rebound + (v0 - rebound) * i as f64 / 200_000.0))
            .fold(0.0, f64::max);
        let leg = |end: f64| {
            let n = 20_000;
            let f = |x: f64| {
                if x == 0.0 {
                    return 0.0;
                }
                let v = end * (1.0 - x * x * x);
                let dv = 3.0 * end.abs() * x * x;
                dv / ((1.0 + chi * v) * u32(v).cbrt())
            };
            let h = 1.0 / n as f64;
            let sum: f64 = (0..=n)
                .map(|i| {
                    let w = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * f(i as f64 * h)
                })
                .sum();
            sum * h / 3.0 * m / k
        };
        let contact_s = if chi == 0.0 {
            // B(2/3, 1/2) = Γ(2/3) Γ(1/2) / Γ(7/6).
            let beta = 1.354_117_939_426_400_4 * 1.772_453_850_905_516 / 0.927_719_333_621_9;
            2.0 * u32(0.0).powf(2.0 / 3.0) / v0 * (2.0 / 3.0) * beta
        } else {
            leg(v0) + leg(rebound)
        };
        Landing {
            peak_n: peak,
            contact_s,
            rebound_mps: rebound,
        }
    }

    /// The raft, held flat, thrown flat at `v0` against a flat wall (the side of a tube
    /// of 100 km, its ring's plane on the wall; gravity along the wall, no
    /// friction, no air): the bounce as ridden.
    fn thrown(chi: f64, v0: f64, dt: f64) -> (Landing, f64, f64) {
        let radius = 1e5;
        let axis = wide_straight(radius);
        let mut rider = Rider::preset("raft").expect("raft");
        let inflated = rider.inflated.as_mut().expect("inflated");
        inflated.damping_s_per_m = chi;
        // Held flat: the closed form is the patches' law alone, and a ring
        // landing flat folds its halves against its crossings' moment.
        inflated.fold_hinges = 0;
        let mut rc = RiderConsts::for_model(&rider, Model::Full);
        rc.full = false;
        let inf = rc.inflated.expect("inflated");
        // Body z (the ring's up) towards the axis, the ring on the wall at +y.
        let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
            Vec3::x(),
            Vec3::z(),
            -Vec3::y(),
        ]));
        let reach = -inf
            .samples()
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min)
            + inf.radius_m;
        let body = Body {
            pos: Vec3::new(10.0, radius - reach - 1e-4, 50.0),
            linvel: Vec3::new(0.0, v0, 0.0),
            rot: UnitQuaternion::from_rotation_matrix(&rot),
            angvel: Vec3::zeros(),
        };
        let water = Water::dry();
        let hints = Hints::new(axis.hint_at(10.0));
        let mut sim = Simulator::new(&axis, &water, rc, Some(0.0), dt, body, hints);
        let gap = |b: &Body| radius - reach - b.pos.y;
        let (mut t_in, mut t_out, mut peak) = (None, None, 0.0f64);
        let mut max_u = 0.0f64;
        for _ in 0..((0.5 / dt) as usize) {
            let g0 = gap(sim.body());
            let t0 = sim.time_s();
            sim.step();
            let g1 = gap(sim.body());
            // The touch and the parting, interpolated where the gap is 0.
            let at = t0 + dt * g0 / (g0 - g1);
            if g0 > 0.0 && g1 <= 0.0 && t_in.is_none() {
                t_in = Some(at);
            }
            if g0 <= 0.0 && g1 > 0.0 && t_in.is_some() && t_out.is_none() {
                t_out = Some(at);
            }
            peak = peak.max(sim.eval().contact_force.norm());
            max_u = max_u.max(-g1);
        }
        let b = sim.body();
        let ride = Landing {
            peak_n: peak,
            contact_s: t_out.expect("parted") - t_in.expect("touched"),
            rebound_mps: b.linvel.y,
        };
        let tilt = (b.rot.to_rotation_matrix() * Vec3::z()).dot(&-Vec3::y());
        (ride, max_u, tilt)
    }

    /// A ring thrown flat onto a flat wall against the closed form of its
    /// contact law (Hunt and Crossley with the membrane's `K √u`): the peak
    /// force, the time on the wall and the rebound speed, undamped
    /// (rebounding at the landing speed) and with the preset's damping.
    #[test]
    fn a_ring_thrown_flat_on_a_wall_bounces_as_the_closed_form_says() {
        let raft = Rider::preset("raft").expect("raft");
        let inf = InflatedConsts::new(raft.inflated.as_ref().expect("inflated"));
        let k = inf.k * inf.n as f64;
        for (chi, v0) in [
            (0.0, 1.0),
            (INFLATED_DAMPING_S_PER_M, 1.0),
            (INFLATED_DAMPING_S_PER_M, 3.0),
        ] {
            let want = closed_form(raft.mass_kg, k, chi, v0);
            let (got, max_u, tilt) = thrown(chi, v0, 0.002);
            eprintln!(
                "chi {chi} s/m at {v0} m/s: peak {:.1} N (closed form {:.1}), on the wall {:.5} s ({:.5}), rebound {:.4} m/s ({:.4}), e {:.3}, deepest {:.4} m, tilt {tilt:.12}",
                got.peak_n,
                want.peak_n,
                got.contact_s,
                want.contact_s,
                got.rebound_mps,
                want.rebound_mps,
                -want.rebound_mps / v0,
                max_u
            );
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            assert!(rel(got.peak_n, want.peak_n) < 0.02, "peak");
            assert!(rel(got.contact_s, want.contact_s) < 0.015, "time");
            assert!(rel(got.rebound_mps, want.rebound_mps) < 0.01, "rebound");
            assert!((1.0 - tilt).abs() < 1e-9, "the ring stays flat on the wall");
            // Second order in the step: a quarter of the step, a sixteenth
            // of the error (a little more where the error is round-off).
            let (fine, _, _) = thrown(chi, v0, 0.0005);
            eprintln!(
                "  at dt 0.0005 s: peak {:.2e}, time {:.2e}, rebound {:.2e} off",
                rel(fine.peak_n, want.peak_n),
                rel(fine.contact_s, want.contact_s),
                rel(fine.rebound_mps, want.rebound_mps)
            );
            assert!(rel(fine.peak_n, want.peak_n) < 0.003, "peak at dt 0.0005");
            assert!(
                rel(fine.contact_s, want.contact_s) < 0.002,
                "time at dt 0.0005"
            );
            assert!(
                rel(fine.rebound_mps, want.rebound_mps) < 0.001,
                "rebound at dt 0.0005"
            );
        }
    }

    /// A chute of radius 0.594 m (a tube a tenth wider than the ring): 40 m
    /// at `slope_deg` down, a 90° bend of 8 m tilted to keep the slope, 20 m;
    /// friction `mu`, water `flow_lps`.
    fn straight_and_bend(slope_deg: f64, mu: f64, flow_lps: f64) -> Axis {
        let turn = slope_deg.to_radians().tan().asin().to_degrees();
        let j = format!(
            r#"{{"name": "s", "tube_radius_m": 0.594, "friction": {mu}, "water_flow_lps": {flow_lps},
            "start": {{"position_m": [0, 0, 30], "heading_deg": 0, "slope_deg": {}}},
            "elements": [
                {{"type": "straight", "length_m": 40}},
                {{"type": "bend", "bend_radius_m": 8, "angle_deg": 90, "turn_deg": {}}},
                {{"type": "straight", "length_m": 20}}]}}"#,
            -slope_deg, -turn
        );
        Design::from_json_str(&j).expect("design").axis
    }

    /// Without friction and damping the tube's springs, its folds and the
    /// hull store what they take: the ring down a frictionless chute (3°,
    /// so that it climbs the bend's wall to about 60°, its halves folding
    /// and unfolding as it rocks) keeps its energy to 1e-3 of what the drop
    /// releases. The error does not come from the step: it is about 1.2 J
    /// (4e-4) at every step from 2 ms to 0.25 ms, and moves by a third either
    /// way with a change of the start pose in its ninth digit (the rocking is
    /// chaotic). What the 2 ms step may add is bounded against a step four
    /// times finer.
    #[test]
    fn a_ring_keeps_its_energy_without_friction_or_damping() {
        let axis = straight_and_bend(3.0, 0.0, 0.0);
        let mut tube = Rider::preset("tube").expect("tube");
        tube.inflated.as_mut().expect("inflated").damping_s_per_m = 0.0;
        tube.damping_ns_per_m2 = 0.0;
        let mut rc = RiderConsts::for_model(&tube, Model::Full);
        rc.full = false;
        let release = tube.mass_kg * crate::math::G * axis.drop_m();
        let water = Water::dry();
        let worst = |dt: f64| {
            let rest = crate::sim::rest::rest_pose(&axis, &rc, 0.0, 1.0).expect("rest");
            let mut sim = Simulator::new(&axis, &water, rc, Some(0.0), dt, rest.body, rest.hints);
            let e0 = sim.energy_j();
            let (mut worst, mut most_fold) = (0.0f64, 0.0f64);
            while sim.eval().com.s < axis.length_m() && sim.time_s() < 30.0 {
                sim.step();
                worst = worst.max((sim.energy_j() - e0).abs());
                let mut h = *sim.hints();
                let r = contacts(
                    &axis,
                    sim.rider(),
                    &inf_of(&sim),
                    Some(0.0),
                    sim.body(),
                    &mut h,
                );
                most_fold = most_fold
                    .max(r.1.fold_rad[0].abs())
                    .max(r.1.fold_rad[1].abs());
            }
            assert!(
                sim.eval().com.s >= axis.length_m(),
                "the ring reaches the end"
            );
            (worst, most_fold)
        };
        let (w1, fold) = worst(0.002);
        let (w2, _) = worst(0.0005);
        eprintln!(
            "ring down a frictionless chute: energy off by at most {w1:.3} J at dt 0.002, {w2:.3} J at 0.0005, of {release:.0} J released ({:.1e}); folds up to {:.0}°",
            w1 / release,
            fold.to_degrees()
        );
        assert!(w1 / release < 1e-3, "energy drifts by {w1} J");
        assert!(w2 / release < 1e-3, "energy drifts by {w2} J at dt 0.0005");
        assert!(
            w1 < 1.5 * w2,
            "the 2 ms step adds to the error: {w1} J against {w2} J"
        );
    }

    fn inf_of(sim: &Simulator) -> InflatedConsts {
        sim.rider().inflated.expect("inflated")
    }

    /// With friction, damping, air and water, what the ride loses is what
    /// they take: the kinetic, potential and stored energy at the end, less
    /// the start's, equals the air's and the water's work and the tube's
    /// friction and damping summed step by step (the trapezoidal rule), to
    /// 1e-3 of what friction and damping took. The fold is where the
    /// springs' energy is least, so it gives no energy to the ride.
    #[test]
    fn a_tubes_friction_and_damping_are_all_it_loses() {
        let axis = straight_and_bend(6.0, 0.1, 40.0);
        let tube = Rider::preset("tube").expect("tube");
        let rc = RiderConsts::for_model(&tube, Model::Full);
        let water = Water::along(&axis, 0.0, 0.5 * tube.wetted_width_m);
        let rest = crate::sim::rest::rest_pose(&axis, &rc, 0.0, 1.0).expect("rest");
        let dt = 0.002;
        let mut sim = Simulator::new(&axis, &water, rc, None, dt, rest.body, rest.hints);
        let power = |sim: &Simulator| {
            let mut h = *sim.hints();
            contacts(&axis, sim.rider(), &inf_of(sim), None, sim.body(), &mut h)
                .1
                .dissipated_w
        };
        let e0 = sim.energy_j();
        let (mut taken, mut before) = (0.0, power(&sim));
        while sim.eval().com.s < axis.length_m() && sim.time_s() < 60.0 {
            sim.step();
            let now = power(&sim);
            taken += 0.5 * (before + now) * dt;
            before = now;
        }
        let (air, water) = sim.work_j();
        let left = sim.energy_j() - e0 - air - water - taken;
        eprintln!(
            "tube down 60 m: friction and damping took {:.1} J, the air {:.1} J, the water {:.1} J; unaccounted {left:.3} J",
            -taken, -air, -water
        );
        assert!(left.abs() < 1e-3 * -taken, "{left} J unaccounted");
    }
}
