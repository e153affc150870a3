//! The integration driver: adaptive Dormand-Prince 5(4) on the scaled model,
//! stepping exactly onto table nodes and onto located contact events.

#![allow(clippy::needless_range_loop)]

use super::dopri::{self, Controller, Deriv, Stages, DOPRI5};
use super::model::{Model, Scaled, Segment};
use crate::error::{Error, Result};

/// Tolerances and budget of the integrator. rtol/atol apply to the scaled
/// state of dynamics.md (translations / b_c, angles R_i / b_c, velocities
/// /(b_c omega_n)).
#[derive(Clone, Debug)]
pub struct SolverOptions {
    pub rtol: f64,
    pub atol: f64,
    /// Budget of attempted steps (accepted + rejected).
    pub max_steps: u64,
    /// First step in seconds; None = Hairer's initial step guess.
    pub first_step: Option<f64>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions { rtol: 1e-6, atol: 1e-9, max_steps: 10_000_000, first_step: None }
    }
}

impl SolverOptions {
    pub fn validate(&self) -> Result<()> {
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return Err(Error::invalid("rtol", self.rtol, "a finite number > 0"));
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(Error::invalid("atol", self.atol, "a finite number > 0"));
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", self.max_steps, "an integer >= 1"));
        }
        if let Some(h) = self.first_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::invalid("first_step", h, "a finite time step > 0 s"));
            }
        }
        Ok(())
    }
}

/// Most output samples one run may record (about 4 GB of output).
pub const MAX_SAMPLES: u64 = 25_000_000;

/// Length of a run in mesh periods and its output sampling.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub periods: u32,
    pub record_periods: u32,
    pub samples_per_period: u32,
}

impl RunSpec {
    pub fn validate(&self) -> Result<()> {
        if self.periods == 0 {
            return Err(Error::invalid("periods", self.periods, "an integer >= 1"));
        }
        if self.record_periods == 0 || self.record_periods > self.periods {
            return Err(Error::invalid(
                "record_periods",
                self.record_periods,
                &format!("an integer in [1, periods = {}]", self.periods),
            ));
        }
        if self.samples_per_period == 0 {
            return Err(Error::invalid("samples_per_period", self.samples_per_period, "an integer >= 1"));
        }
        // Each sample costs 168 bytes of output; refuse what cannot be held.
        let total = self.record_periods as u64 * self.samples_per_period as u64;
        if total > MAX_SAMPLES {
            return Err(Error::invalid(
                "samples_per_period",
                self.samples_per_period,
                &format!("record_periods * samples_per_period <= {MAX_SAMPLES} (got {total})"),
            ));
        }
        Ok(())
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Status {
    Success,
    StepBudgetExceeded,
    StepSizeTooSmall,
}

/// Solver statistics of one run.
#[derive(Clone, Debug)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub rhs_evaluations: u64,
    /// Located contact events (contact loss, re-contact, back-side contact).
    pub events: u64,
    pub status: Status,
    pub message: String,
}

/// One located contact event: the time, lambda there (SI) and the contact
/// mode before and after (+1: lambda > b, 0: |lambda| <= b, -1: lambda < -b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEvent {
    pub t: f64,
    pub lambda: f64,
    pub from: i8,
    pub to: i8,
}

/// Uniform output samples over the last `record_periods` mesh periods
/// (samples_per_period per period, from the first recorded period start, end
/// excluded). `t` is the absolute time since the start of the run, s.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub q: Vec<[f64; 8]>,
    pub dq: Vec<[f64; 8]>,
    pub lambda: Vec<f64>,
    pub dte: Vec<f64>,
    pub fn_: Vec<f64>,
    pub km: Vec<f64>,
    pub e: Vec<f64>,
    /// The SI state at every mesh-period start, all periods (periods + 1
    /// values when the run completes), the Poincare samples.
    pub strobe: Vec<[f64; 16]>,
    pub final_state: [f64; 16],
    /// Every located contact event of the run.
    pub events: Vec<ContactEvent>,
    /// Time (s) spent in drive-side contact (lambda > b), free flight
    /// (|lambda| <= b) and back-side contact (lambda < -b) during the recorded
    /// periods, exact (from the event times, not from the samples).
    pub mode_time: [f64; 3],
    pub stats: Stats,
}

/// The scaled right-hand side on one table segment in one contact mode, as
/// seen from a step start (dt = time since the step start, scaled).
struct SegRhs<'a> {
    sc: &'a Scaled,
    seg: Segment,
    mode: i8,
    du0: f64,
    inv_p: f64,
}

impl Deriv<16> for SegRhs<'_> {
    #[inline(always)]
    fn eval(&mut self, dt: f64, y: &[f64; 16], out: &mut [f64; 16]) {
        self.sc.rhs(&self.seg, self.mode, self.du0 + dt * self.inv_p, y, out);
    }
}

/// Which contact mode the dead zone f(lambda) is in: +1 drive-side contact
/// (lambda > b), 0 free flight (|lambda| <= b), -1 back-side contact.
/// Near a boundary (within `EVENT_TOL`) the mode is the side lambda moves to.
fn classify(lam: f64, dlam: f64, b: f64) -> i8 {
    if (lam - b).abs() <= EVENT_TOL {
        if dlam > 0.0 {
            1
        } else if b > 0.0 {
            0
        } else {
            -1
        }
    } else if (lam + b).abs() <= EVENT_TOL {
        if dlam < 0.0 {
            -1
        } else if b > 0.0 {
            0
        } else {
            1
        }
    } else if lam > b {
        1
    } else if lam < -b {
        -1
    } else {
        0
    }
}

/// Events are located until |lambda -+ b| <= EVENT_TOL in units of b_c.
const EVENT_TOL: f64 = 1e-12;

fn mode_index(mode: i8) -> usize {
    match mode {
        1 => 0,
        0 => 1,
        _ => 2,
    }
}

/// Coefficients of lambda_s(theta) over a step (the DOPRI5 continuous
/// extension projected on lambda, minus the linear e of the segment).
#[inline(always)]
fn lambda_poly(sc: &Scaled, y0: &[f64; 16], y1: &[f64; 16], k: &Stages<16>, h: f64, e0: f64, de_dtau: f64) -> [f64; 5] {
    let l0 = sc.lambda(y0, 0, 0.0);
    let l1 = sc.lambda(y1, 0, 0.0);
    // The position rows of the stages are the stage velocities.
    let mut lk = [0.0; 7];
    for (j, v) in lk.iter_mut().enumerate() {
        *v = sc.lambda(&k[j], 0, 0.0);
    }
    let ydiff = l1 - l0;
    let bspl = h * lk[0] - ydiff;
    let mut r4 = 0.0;
    for j in 0..7 {
        r4 += DOPRI5.d[j] * lk[j];
    }
    // e is linear on the segment, reproduced exactly by the interpolant with
    // r0 = e0, r1 = h de/dtau and zero higher terms.
    [l0 - e0, ydiff - h * de_dtau, bspl, ydiff - h * lk[6] - bspl, h * r4]
}

/// First root in (0, 1] of the boundary functions of `mode` on the step, as
/// (theta, new mode), found by sampling the interpolant at 8 points and
/// refining the first bracket by the Illinois method (Dahlquist & Bjorck,
/// Numerical Methods, 6.2). None if the step stays in the mode.
fn find_event(p: &[f64; 5], mode: i8, b: f64) -> Option<(f64, i8)> {
    // Boundaries that can be crossed from `mode`: (offset c, outside sign s):
    // g = lambda - c leaves the mode when s g > 0.
    let (bounds, nb): ([(f64, f64, i8); 2], usize) = match mode {
        1 => ([(b, -1.0, if b > 0.0 { 0 } else { -1 }), (0.0, 0.0, 0)], 1),
        -1 => ([(-b, 1.0, if b > 0.0 { 0 } else { 1 }), (0.0, 0.0, 0)], 1),
        _ => ([(b, 1.0, 1), (-b, -1.0, -1)], 2),
    };
    // Quick exclusion: bounds of the interpolant over theta in [0, 1] from
    // theta (1 - theta) <= 1/4, theta^2 (1 - theta) <= 4/27 and
    // theta^2 (1 - theta)^2 <= 1/16; most steps are far from a boundary.
    let spread = 0.25 * p[2].abs() + (4.0 / 27.0) * p[3].abs() + 0.0625 * p[4].abs();
    let lo = p[0] + p[1].min(0.0) - spread;
    let hi = p[0] + p[1].max(0.0) + spread;
    let mut possible = false;
    for &(c, sgn, _) in &bounds[..nb] {
        if (sgn > 0.0 && hi > c) || (sgn < 0.0 && lo < c) {
            possible = true;
        }
    }
    if !possible {
        return None;
    }
    const NS: usize = 8;
    let mut prev = 0.0;
    for i in 1..=NS {
        let th = i as f64 / NS as f64;
        let lam = dopri::eval_scalar(p, th);
        let mut hit: Option<usize> = None;
        let mut best = f64::INFINITY;
        for (m, &(c, sgn, _)) in bounds[..nb].iter().enumerate() {
            if sgn * (lam - c) > 0.0 {
                // Of two boundaries crossed in one sample interval take the
                // earlier root.
                let r = illinois(p, c, prev, th);
                if r < best {
                    best = r;
                    hit = Some(m);
                }
            }
        }
        if let Some(m) = hit {
            return Some((best, bounds[m].2));
        }
        prev = th;
    }
    None
}

/// Root of lambda(theta) - c in [a, b], a on the inside, b outside
/// (Illinois variant of regula falsi; the root is refined further by Newton
/// on the retaken step, so 1e-13 in theta suffices here).
fn illinois(p: &[f64; 5], c: f64, a: f64, b: f64) -> f64 {
    let g = |t: f64| dopri::eval_scalar(p, t) - c;
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (g(a), g(b));
    if ga == 0.0 || ga * gb > 0.0 {
        // The start of the step sits on the boundary within rounding.
        return a;
    }
    let mut x = b;
    for _ in 0..100 {
        x = b - gb * (b - a) / (gb - ga);
        let gx = g(x);
        if gx == 0.0 {
            return x;
        }
        if gx * gb < 0.0 {
            a = b;
            ga = gb;
        } else {
            // The end a is retained twice: halve its value (Illinois).
            ga *= 0.5;
        }
        b = x;
        gb = gx;
        if (b - a).abs() < 1e-13 {
            break;
        }
    }
    x
}

/// Integrate `model` over `run.periods` mesh periods from `y0` (SI; default:
/// `model.static_equilibrium()`), t = 0 at mesh phase 0.
///
/// The scaled equations (dynamics.md, "Scaling") are integrated by DOPRI5
/// (see `dopri`). Each step stays inside one segment of the merged table
/// nodes of km and e and inside one contact mode: a step that would pass a
/// node is shortened to end exactly on it; a step in which lambda crosses
/// +-b (located on the continuous extension) is retaken to end on the
/// crossing, refined by Newton iterations on the step length until
/// |lambda -+ b| <= 1e-12 b_c. After a node or an event the derivative is
/// re-evaluated (the right-hand side is not smooth there).
pub fn simulate(model: &Model, run: &RunSpec, opts: &SolverOptions, y0: Option<[f64; 16]>) -> Result<Trajectory> {
    model.validate()?;
    run.validate()?;
    opts.validate()?;
    if let Some(y) = y0 {
        for (i, v) in y.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid(&format!("y0[{i}]"), *v, "a finite number"));
            }
        }
    }
    let sc = Scaled::new(model);
    let y_si0 = y0.unwrap_or_else(|| model.static_equilibrium());
    Ok(dispatch(model, &sc, run, opts, &y_si0))
}

/// Run the integration loop compiled for the best vector width this CPU
/// offers. The AVX2 copy performs the same IEEE operations in the same order
/// (no FMA contraction: Rust never fuses a * b + c on its own), so both
/// copies give bit-identical results; AVX2 only packs 4 lanes instead of 2.
fn dispatch(model: &Model, sc: &Scaled, run: &RunSpec, opts: &SolverOptions, y_si0: &[f64; 16]) -> Trajectory {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && !force_baseline() {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { integrate_avx2(model, sc, run, opts, y_si0) };
        }
    }
    integrate(model, sc, run, opts, y_si0)
}

thread_local! {
    static FORCE_BASELINE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn force_baseline() -> bool {
    FORCE_BASELINE.with(|c| c.get())
}

/// Run `f` with the baseline (SSE2) copy of the loop on this thread: for the
/// test that both copies agree bit for bit.
#[cfg(test)]
pub(crate) fn with_baseline<R>(f: impl FnOnce() -> R) -> R {
    FORCE_BASELINE.with(|c| c.set(true));
    let r = f();
    FORCE_BASELINE.with(|c| c.set(false));
    r
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2(model: &Model, sc: &Scaled, run: &RunSpec, opts: &SolverOptions, y_si0: &[f64; 16]) -> Trajectory {
    integrate(model, sc, run, opts, y_si0)
}

#[inline(always)]
fn integrate(model: &Model, sc: &Scaled, run: &RunSpec, opts: &SolverOptions, y_si0: &[f64; 16]) -> Trajectory {
    let (rtol, atol) = (opts.rtol, opts.atol);
    let period = sc.period;
    let inv_p = 1.0 / period;
    let nseg = sc.segments.len();
    let b = sc.b;
    let n_active = if sc.elastic { 16 } else { 4 };
    let bc = model.length_scale();
    let w = sc.omega_n;
    let kmean = model.km.mean();

    let mut z = [0.0; 16];
    for i in 0..16 {
        z[i] = y_si0[i] / sc.scale[i];
    }
    if !sc.elastic {
        for i in [0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14] {
            z[i] = 0.0;
        }
    }
    let to_si = |z: &[f64; 16]| -> [f64; 16] {
        let mut y = [0.0; 16];
        for i in 0..16 {
            y[i] = z[i] * sc.scale[i];
        }
        y
    };

    let periods = run.periods;
    let n_rec = run.periods - run.record_periods;
    let spp = run.samples_per_period;
    let n_samples = (run.record_periods as usize) * (spp as usize);
    // A run stopped early by its budget never fills huge requests: start
    // with at most a million samples and let the vectors grow.
    let cap = n_samples.min(1 << 20);
    let mut traj = Trajectory {
        t: Vec::with_capacity(cap),
        q: Vec::with_capacity(cap),
        dq: Vec::with_capacity(cap),
        lambda: Vec::with_capacity(cap),
        dte: Vec::with_capacity(cap),
        fn_: Vec::with_capacity(cap),
        km: Vec::with_capacity(cap),
        e: Vec::with_capacity(cap),
        strobe: Vec::with_capacity((periods as usize + 1).min(1 << 16)),
        final_state: [0.0; 16],
        events: Vec::new(),
        mode_time: [0.0; 3],
        stats: Stats {
            accepted: 0,
            rejected: 0,
            rhs_evaluations: 0,
            events: 0,
            status: Status::Success,
            message: String::new(),
        },
    };
    traj.strobe.push(to_si(&z));
    let sample_tau = |k: usize| -> f64 { (n_rec as f64 + k as f64 / spp as f64) * period };
    let mut next_sample = 0usize;

    // Position in the tables: period n, segment j; tau is the absolute scaled time.
    let mut n: u32 = 0;
    let mut j: usize = 0;
    let mut tau = 0.0f64;
    let seg_start = |n: u32, seg: &Segment| (n as f64 + seg.s0) * period;
    let seg_end = |n: u32, seg: &Segment| (n as f64 + seg.s1) * period;

    let mut k: Stages<16> = [[0.0; 16]; 7];
    let mut y1 = [0.0; 16];
    let mut evals: u64 = 0;

    // Initial mode from lambda and its rate.
    let mut mode = {
        let seg = &sc.segments[0];
        let lam = sc.lambda(&z, 0, seg.e0);
        let dlam = sc.lambda(&z, 8, seg.de * inv_p);
        classify(lam, dlam, b)
    };
    {
        let seg = sc.segments[0];
        sc.rhs(&seg, mode, 0.0, &z, &mut k[0]);
        evals += 1;
    }
    let mut h = match opts.first_step {
        Some(hs) => hs * w,
        None => {
            let seg = sc.segments[0];
            let m = mode;
            let mut f = SegRhs { sc, seg, mode: m, du0: 0.0, inv_p };
            let f0 = k[0];
            evals += 1;
            dopri::initial_step(&mut f, &z, &f0, rtol, atol, n_active)
        }
    };
    h = h.min(period);
    let mut ctl = Controller::new();
    let mut zero_length_switches = 0u32;
    let mut just_rejected = false;

    let emit = |traj: &mut Trajectory, zs: &[f64; 16], seg: &Segment, du: f64, t_tau: f64| {
        let du = du.clamp(0.0, seg.s1 - seg.s0);
        let kappa = seg.kappa0 + seg.dkappa * du;
        let e_s = seg.e0 + seg.de * du;
        let lam = sc.lambda(zs, 0, e_s);
        let dlam = sc.lambda(zs, 8, seg.de * inv_p);
        let (f, damp) = if lam > b {
            (lam - b, true)
        } else if lam < -b {
            (lam + b, true)
        } else {
            (0.0, sc.damp_in_free)
        };
        let fns = kappa * f + if damp { sc.zm2 * dlam } else { 0.0 };
        let y = to_si(zs);
        traj.t.push(t_tau / w);
        let mut q = [0.0; 8];
        let mut dq = [0.0; 8];
        q.copy_from_slice(&y[..8]);
        dq.copy_from_slice(&y[8..]);
        traj.q.push(q);
        traj.dq.push(dq);
        traj.lambda.push(lam * bc);
        traj.dte.push((lam + e_s) * bc);
        traj.fn_.push(fns * kmean * bc);
        traj.km.push(kappa * kmean);
        traj.e.push(e_s * bc);
    };

    // Step onto the start of the next table segment at its node time: wrap
    // to the next period (strobing the state; done after the last one), then
    // the right-hand side there. Used after a node landing and when a located
    // event ended exactly on the node; a macro so that it can leave the loop.
    macro_rules! enter_next_segment {
        ($outer:lifetime, $t_node:expr) => {
            tau = $t_node;
            j += 1;
            if j == nseg {
                j = 0;
                n += 1;
                traj.strobe.push(to_si(&z));
                if n == periods {
                    break $outer;
                }
            }
            let nseg_ = sc.segments[j];
            sc.rhs(&nseg_, mode, 0.0, &z, &mut k[0]);
            evals += 1;
        };
    }
    let max_steps = opts.max_steps;
    'outer: loop {
        let seg = sc.segments[j];
        let t_end_seg = seg_end(n, &seg);
        let du0 = (tau - seg_start(n, &seg)) * inv_p;
        let dist = t_end_seg - tau;
        if dist <= 0.0 {
            // On the node already (a located event ended exactly there).
            enter_next_segment!('outer, t_end_seg);
            continue;
        }
        let mut landing = false;
        // Stretch a step by up to 10 % to land on the node rather than leave
        // a sliver, but never right after a rejection: the retry must be
        // shorter than the rejected step, or it would be retried forever.
        let stretch = if just_rejected { 1.0 } else { 1.1 };
        if h * stretch >= dist {
            h = dist;
            landing = true;
        } else if 2.0 * h > dist {
            h = 0.5 * dist;
        }
        if traj.stats.accepted + traj.stats.rejected >= max_steps {
            traj.stats.status = Status::StepBudgetExceeded;
            traj.stats.message = format!(
                "step budget of {max_steps} attempted steps exceeded at t = {:e} s (period {} of {periods})",
                tau / w,
                n
            );
            break 'outer;
        }
        let h_min = 1e-13 * tau.abs().max(period);
        if !landing && h < h_min {
            traj.stats.status = Status::StepSizeTooSmall;
            traj.stats.message = format!(
                "step size {:e} s fell below the smallest allowed at t = {:e} s (period {} of {periods})",
                h / w,
                tau / w,
                n
            );
            break 'outer;
        }
        let m = mode;
        let mut f = SegRhs { sc, seg, mode: m, du0, inv_p };
        let err = dopri::step(&mut f, &z, h, &mut k, &mut y1, rtol, atol, n_active);
        evals += 6;
        let err = if err.is_finite() { err } else { 1e10 };
        let (ok, hn) = ctl.decide(h, err);
        if !ok {
            traj.stats.rejected += 1;
            just_rejected = true;
            h = hn;
            continue;
        }
        just_rejected = false;
        traj.stats.accepted += 1;
        let de_dtau = seg.de * inv_p;
        let e_start = seg.e0 + seg.de * du0;
        let poly = lambda_poly(sc, &z, &y1, &k, h, e_start, de_dtau);
        let mut step_h = h;
        let mut new_mode = mode;
        let mut event = false;
        let mut split: Option<(f64, i8)> = None;
        if let Some((theta, to)) = find_event(&poly, mode, b) {
            if b == 0.0 {
                let _ = to;
                // Without backlash f(lambda) = lambda on both sides: the
                // right-hand side is smooth through lambda = 0, so the step
                // stands; only the bookkeeping of the side changes (at the
                // first root; the side at the step end decides the mode).
                let lam_end = dopri::eval_scalar(&poly, 1.0);
                let end_mode = if lam_end >= 0.0 { 1 } else { -1 };
                // Two crossings within one step leave the side unchanged.
                if end_mode != mode {
                    split = Some((theta, end_mode));
                }
            } else if theta * h <= 1e-12 * period {
                // Already outside at the step start (grazing after a switch):
                // switch without a step, at most twice in a row.
                if zero_length_switches < 2 {
                    zero_length_switches += 1;
                    traj.stats.accepted -= 1;
                    traj.stats.events += 1;
                    let lam = sc.lambda(&z, 0, e_start);
                    traj.events.push(ContactEvent { t: tau / w, lambda: lam * bc, from: mode, to });
                    mode = to;
                    sc.rhs(&seg, mode, du0, &z, &mut k[0]);
                    evals += 1;
                    continue;
                }
            } else {
                // Retake the step to end on the crossing; Newton on the step
                // length drives the endpoint residual below EVENT_TOL.
                let target = match (mode, to) {
                    (1, _) => b,
                    (-1, _) => -b,
                    (_, 1) => b,
                    _ => -b,
                };
                let mut hs = theta * h;
                for it in 0..6 {
                    let _ = dopri::step(&mut f, &z, hs, &mut k, &mut y1, rtol, atol, n_active);
                    evals += 6;
                    if it == 5 {
                        break;
                    }
                    let lam = sc.lambda(&y1, 0, e_start + de_dtau * hs);
                    let g = lam - target;
                    if g.abs() <= EVENT_TOL {
                        break;
                    }
                    let dg = sc.lambda(&y1, 8, de_dtau);
                    let dh = -g / dg;
                    if !dh.is_finite() || dh.abs() > 0.5 * hs {
                        break;
                    }
                    hs = (hs + dh).min(dist);
                }
                step_h = hs;
                new_mode = to;
                event = true;
                landing = false;
            }
        }
        zero_length_switches = 0;
        // Output samples in [tau, tau + step_h) from the continuous extension.
        let t_next = tau + step_h;
        if next_sample < n_samples && sample_tau(next_sample) < t_next {
            let dense = dopri::Dense::new(&z, &y1, &k, step_h);
            let mut zs = [0.0; 16];
            while next_sample < n_samples {
                let ts = sample_tau(next_sample);
                if ts >= t_next {
                    break;
                }
                let theta = ((ts - tau) / step_h).clamp(0.0, 1.0);
                dense.eval(theta, &mut zs);
                emit(&mut traj, &zs, &seg, du0 + (ts - tau) * inv_p, ts);
                next_sample += 1;
            }
        }
        if n >= n_rec {
            match split {
                Some((theta, to)) => {
                    traj.mode_time[mode_index(mode)] += theta * step_h / w;
                    traj.mode_time[mode_index(to)] += (1.0 - theta) * step_h / w;
                }
                None => traj.mode_time[mode_index(mode)] += step_h / w,
            }
        }
        if let Some((theta, to)) = split {
            let lam = dopri::eval_scalar(&poly, theta);
            traj.events.push(ContactEvent { t: (tau + theta * step_h) / w, lambda: lam * bc, from: mode, to });
            traj.stats.events += 1;
            mode = to;
        }
        z = y1;
        if event {
            tau = t_next;
            let lam = sc.lambda(&z, 0, e_start + de_dtau * step_h);
            traj.events.push(ContactEvent { t: tau / w, lambda: lam * bc, from: mode, to: new_mode });
            traj.stats.events += 1;
            mode = new_mode;
            sc.rhs(&seg, mode, (tau - seg_start(n, &seg)) * inv_p, &z, &mut k[0]);
            evals += 1;
            h = hn;
            continue;
        }
        if landing {
            enter_next_segment!('outer, t_end_seg);
            // The proposal from the shortened step (its error is small, so
            // the PI factor grows it, by at most 10): after a jump of km the
            // old, larger proposal was rejected more often.
            h = hn;
        } else {
            tau = t_next;
            k[0] = k[6];
            h = hn;
        }
    }
    traj.final_state = to_si(&z);
    traj.stats.rhs_evaluations = evals;
    if traj.stats.status == Status::Success {
        traj.stats.message = format!("completed {periods} mesh periods");
    }
    traj
}
