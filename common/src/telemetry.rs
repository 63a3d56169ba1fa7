//! Per-step records of each role (what the trajectory file is made of). The in-process sim and
//! the three-process loop build the very same records and join them with the same code, which
//! is why their `trajectory.csv` files are byte-identical in lockstep.

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

use crate::MAX_ORDER;

/// What the plant did at step k: the state at the start of the step and the actuator output
/// u_s held over [t_k, t_k + dt).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::PlantRecord.v1")
)]
pub struct PlantRecord {
    /// The step k (= the sequence number in lockstep).
    pub step: u64,
    /// t_k = k · dt.
    pub t: f64,
    /// σ(t_k) ∈ 1..M.
    pub mode: u32,
    /// System order n (entries of `x` past n are zero).
    pub n: u32,
    /// x(t_k), the true state (entries past n are zero).
    pub x: [f64; MAX_ORDER],
    /// Hysteresis output u_s(v) after the command of this step was applied.
    pub u_s: f64,
    /// Disturbance d(x_k, t_k).
    pub d: f64,
}

/// What the attacker did at step k.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::AttackRecord.v1")
)]
pub struct AttackRecord {
    /// The step k.
    pub step: u64,
    /// x̌_k, what the controller received.
    pub x_attacked: [f64; MAX_ORDER],
    /// Command forwarded to the plant.
    pub v: f64,
    /// Actuator injection ϱ_u held over the step.
    pub rho_u: f64,
    /// Index of the active profile in the run's list of profiles (swaps change it).
    pub profile: u32,
}

/// The controller's internal signals at step k (before its states were advanced).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ControllerRecord.v1")
)]
pub struct ControllerRecord {
    /// The step k.
    pub step: u64,
    /// ν(t_k), the control law (77) before the event trigger.
    pub nu: f64,
    /// v(t_k), the command in force after the trigger decided.
    pub v: f64,
    /// 1 when this step transmitted a new command (an ETM event).
    pub event: u32,
    /// ž_i, i = 1..n.
    pub z: [f64; MAX_ORDER],
    /// Θ̂_i, i = 1..n.
    pub theta: [f64; MAX_ORDER],
    /// Φ_i (Nussbaum arguments), i = 1..n.
    pub big_phi: [f64; MAX_ORDER],
    /// Λ_i (compensating signals), i = 1..n − 1.
    pub lambda: [f64; MAX_ORDER],
    /// α_i^f (filtered virtual controls), i = 1..n − 1.
    pub alpha_f: [f64; MAX_ORDER],
    /// φ̂_1, the disturbance observer's adaptive estimate (55).
    pub phi_hat: f64,
    /// Υ̂_1 = m_1 (h_1 − η_1), the observer's disturbance estimate (56).
    pub upsilon: f64,
    /// h_1 = ž_n − ξ_1 (48).
    pub h1: f64,
}

/// One trajectory row: the three records of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrajectoryRow {
    /// The plant's record of the step.
    pub plant: PlantRecord,
    /// The attacker's record of the step.
    pub attack: AttackRecord,
    /// The controller's record of the step.
    pub controller: ControllerRecord,
}

/// Header line of `trajectory.csv` for order n (without the newline). An n outside
/// 1..=[`MAX_ORDER`] (a value read from a file) is taken as the nearest order in it: the
/// header never panics and never grows past the columns a record has.
pub fn csv_header(n: usize) -> String {
    let n = n.clamp(1, MAX_ORDER);
    let mut h = vec!["step".to_string(), "t".into(), "sigma".into()];
    fn idx(p: &'static str, m: usize) -> impl Iterator<Item = String> {
        (1..=m).map(move |i| format!("{p}{i}"))
    }
    h.extend(idx("x", n));
    h.extend(idx("xa", n));
    h.extend(["v", "nu", "u_s", "rho_u", "d", "event", "profile"].map(String::from));
    h.extend(idx("z", n));
    h.extend(idx("theta", n));
    h.push("phi_hat1".into());
    h.extend(idx("Phi", n));
    h.push("upsilon1".into());
    h.push("h1".into());
    h.extend(idx("Lambda", n - 1));
    h.extend(idx("alpha_f", n - 1));
    h.join(",")
}

/// Appends one CSV row (with newline). Floats use Rust's shortest round-trip form, so equal
/// values always give equal bytes. n is clamped to 1..=[`MAX_ORDER`] as in [`csv_header`].
pub fn write_csv_row(out: &mut String, n: usize, r: &TrajectoryRow) {
    let n = n.clamp(1, MAX_ORDER);
    use std::fmt::Write;
    let p = &r.plant;
    let a = &r.attack;
    let c = &r.controller;
    let _ = write!(out, "{},{},{}", p.step, p.t, p.mode);
    let list = |out: &mut String, v: &[f64]| {
        for x in v {
            let _ = write!(out, ",{x}");
        }
    };
    list(out, &p.x[..n]);
    list(out, &a.x_attacked[..n]);
    let _ = write!(
        out,
        ",{},{},{},{},{},{},{}",
        c.v, c.nu, p.u_s, a.rho_u, p.d, c.event, a.profile
    );
    list(out, &c.z[..n]);
    list(out, &c.theta[..n]);
    let _ = write!(out, ",{}", c.phi_hat);
    list(out, &c.big_phi[..n]);
    let _ = write!(out, ",{},{}", c.upsilon, c.h1);
    list(out, &c.lambda[..n - 1]);
    list(out, &c.alpha_f[..n - 1]);
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_row_have_the_same_number_of_columns() {
        for n in 2..=MAX_ORDER {
            let mut row = String::new();
            write_csv_row(&mut row, n, &TrajectoryRow::default());
            assert_eq!(
                csv_header(n).split(',').count(),
                row.trim_end().split(',').count()
            );
        }
    }

    #[test]
    fn an_order_outside_the_frames_never_panics_and_is_clamped() {
        for (n, like) in [(0, 1), (9, MAX_ORDER), (usize::MAX, MAX_ORDER)] {
            let mut row = String::new();
            write_csv_row(&mut row, n, &TrajectoryRow::default());
            let mut want = String::new();
            write_csv_row(&mut want, like, &TrajectoryRow::default());
            assert_eq!(row, want, "n = {n}");
            assert_eq!(csv_header(n), csv_header(like), "n = {n}");
        }
    }
}
