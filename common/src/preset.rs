//! Controller parameter sets. `paper` is section IV of the paper verbatim; `tuned` is this
//! project's choice of the free parameters (see docs/EQUATIONS.md and docs/REPRODUCTION.md).

use serde::{Deserialize, Serialize};

/// How ξ_1(0) of the disturbance observer (49) is chosen; the paper does not say.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Xi1Init {
    /// ξ_1(0) = 0, so h_1(0) = ž_n(0) and Υ̂_1(0) = m_1 ž_n(0) (docs/EQUATIONS.md note 9).
    Zero,
    /// ξ_1(0) = ž_n(0), so h_1(0) = 0 and Υ̂_1(0) = −m_1 η_1(0).
    Match,
}

/// Fuzzy basis ψ: rule l has centre `centres[l]` in every input, membership
/// μ_l(z) = exp(−(z − c_l)² / width).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzyParams {
    /// Rule centres c_l, one per rule l (the same in every input).
    pub centres: Vec<f64>,
    /// Width w of the Gaussian memberships μ_l(z) = exp(−(z − c_l)²/w).
    pub width: f64,
}

/// Event-trigger constants (72)–(74) and those of the comparison strategies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EtmParams {
    /// M_1: switch between the relative and the fixed threshold on |v| (docs/EQUATIONS.md note 6).
    pub m1: f64,
    /// δ_1: relative threshold while |v| ≤ M_1.
    pub delta1: f64,
    /// μ_1: absolute part of the threshold while |v| ≤ M_1.
    pub mu1: f64,
    /// μ_2: fixed threshold while |v| > M_1.
    pub mu2: f64,
    /// Threshold of the `fixed` strategy: |ν − v| ≥ fixed_mu.
    pub fixed_mu: f64,
    /// Relative part of the `relative` strategy: |ν − v| ≥ relative_delta |v| + relative_mu.
    pub relative_delta: f64,
    /// Absolute part of the `relative` strategy's threshold.
    pub relative_mu: f64,
}

/// Baseline (non-resilient) controller: command-filtered backstepping with the control
/// direction assumed known (no Nussbaum search), no disturbance observer, and no model of the
/// attacks. Same filter (6) as the resilient controller; its gains c_i^b are `c` when given,
/// else matched to the resilient loop's (docs/EQUATIONS.md, "Fair baseline").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineParams {
    /// Assumed control gain of the actuator path (the nominal φ of the hysteresis).
    pub assumed_gain: f64,
    /// The baseline's own gains c_i. Absent: matched to the resilient loop's effective gains
    /// when the scenario is loaded (docs/EQUATIONS.md, "Fair baseline").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<Vec<f64>>,
}

/// Which named parts of the resilient scheme run (`controller.params.mechanisms`), for the
/// ablation `cpsloop ablate --mechanisms`. Every switch true is the paper's scheme; a false
/// switch replaces that part as its comment says. The baseline ignores all but
/// `event_trigger`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mechanisms {
    /// The Nussbaum gain N(Φ_i) of (18)(78). False: N(Φ_i) → −|N(Φ_i)|, the stabilising
    /// control direction known, the adaptive magnitude kept.
    pub nussbaum: bool,
    /// The compensating signals Λ_i of (7). False: Λ_i ≡ 0 in (18)(19), (7) not integrated.
    pub compensating: bool,
    /// The command filter (6). False: α_i^f → α_i (step i + 1 uses the unfiltered virtual
    /// control of this sample, e_i = 0); the laws use no α̇_i, so nothing else changes.
    pub command_filter: bool,
    /// The disturbance observer (48)(49)(55)(56). False: Υ̂_1 ≡ 0 in (78).
    pub observer: bool,
    /// The fuzzy approximator ψ. False: s_i = ψᵀψ → 0 in (18)–(20), (49), (55), (78)–(80).
    pub fuzzy: bool,
    /// The event trigger (72)–(74). False: ν transmitted every sample, with (74)'s (δ, μ)
    /// kept inside (77) (the `time-regime` strategy).
    pub event_trigger: bool,
}

impl Default for Mechanisms {
    fn default() -> Self {
        Self {
            nussbaum: true,
            compensating: true,
            command_filter: true,
            observer: true,
            fuzzy: true,
            event_trigger: true,
        }
    }
}

impl Mechanisms {
    /// True for the paper's scheme (every switch on).
    pub fn is_paper(&self) -> bool {
        *self == Self::default()
    }
}

/// All controller parameters for a plant of order n (vectors indexed by step i = 1..n).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// c_i, i = 1..n: virtual-control gains (18)(34)(42)(78).
    pub c: Vec<f64>,
    /// σ_i, i = 1..n: leakage of Θ̂_i (20)(80).
    pub sigma: Vec<f64>,
    /// k_i, i = 1..n: FLS bound constants (18)(78).
    pub k: Vec<f64>,
    /// r_{i1} of the compensating signals (7), i = 1..n (only the first n − 1 drive a Λ_i; the
    /// n-th is kept as printed, unused: docs/EQUATIONS.md note 10).
    pub r1: Vec<f64>,
    /// r_{i2} of the finite-time term −r_{i2} [Λ_i]^{2q−1} of (7), i = 1..n (the n-th unused).
    pub r2: Vec<f64>,
    /// r_{i3}, i = 1..n − 1, of the regularised W_i Λ_i in (7).
    pub r3: Vec<f64>,
    /// p̄ ≥ 2 of q = (2p̄ − 1)/(2p̄ + 1).
    pub p_bar: f64,
    /// ε_Λ regularising W_i Λ_i = (|ž_i Λ_i| + r_{i3} e_i²) Λ_i / (Λ_i² + ε_Λ)
    /// (docs/EQUATIONS.md note 2).
    pub eps_lambda: f64,
    /// Finite-time command filter (6) gains η_{i0}, i = 1..n − 1 (the square-root term).
    pub eta0: Vec<f64>,
    /// Finite-time command filter (6) gains η_{i1}, i = 1..n − 1 (the sign term).
    pub eta1: Vec<f64>,
    /// Disturbance observer: σ_{n1}, the leakage of φ̂_1 in (55).
    pub sigma_n1: f64,
    /// Disturbance observer: k_{n1} of (49) and (55).
    pub k_n1: f64,
    /// Disturbance observer: gain m_1 of (49), (55) and Υ̂_1 = m_1 (h_1 − η_1) of (56).
    pub m1: f64,
    /// Disturbance observer: gain b_1 of (49) and (56).
    pub b1: f64,
    /// γ_1 of the tanh terms of (77).
    pub gamma1: f64,
    /// φ_0, the known gain dividing the observer term −Υ̂_1/φ_0 of (78).
    pub phi0: f64,
    /// Initial adaptive estimates Θ̂_i(0), i = 1..n.
    pub theta0: Vec<f64>,
    /// Initial observer estimate φ̂_1(0).
    pub phi_hat0: f64,
    /// Initial Nussbaum arguments Φ_i(0), i = 1..n (docs/EQUATIONS.md note 8).
    pub big_phi0: Vec<f64>,
    /// Initial compensating signals Λ_i(0), i = 1..n − 1.
    pub lambda0: Vec<f64>,
    /// How ξ_1(0) is chosen (docs/EQUATIONS.md note 9).
    pub xi1_init: Xi1Init,
    /// η_1(0), the observer state of (56).
    pub eta1_0: f64,
    /// The fuzzy basis ψ shared by every step and the observer.
    pub fuzzy: FuzzyParams,
    /// The event-trigger constants.
    pub etm: EtmParams,
    /// The parameters only the non-resilient baseline uses.
    pub baseline: BaselineParams,
    /// Which parts of the scheme run (all: the paper's); absent from a scenario when all run.
    #[serde(default, skip_serializing_if = "Mechanisms::is_paper")]
    pub mechanisms: Mechanisms,
}

/// Names of the built-in presets.
pub const PRESET_NAMES: [&str; 4] = ["paper", "paper-free", "tuned", "baseline-tuned"];

/// The preset of `--controller baseline-tuned` (the baseline's own searched parameters).
pub const BASELINE_TUNED_PRESET: &str = "baseline-tuned";

impl ControllerParams {
    /// Section IV of the paper, verbatim where it gives a number (n = 2). Free choices:
    /// 5 rules centred at −2..2 with width 4 (public codes of this family), Φ(0) = 0,
    /// Λ(0) = 0, ξ_1(0) = ž_n(0), η_1(0) = 0, ε_Λ = 1e-4, p̄ = 2. The filter pair printed
    /// first (η10 = 5, η11 = 1) is used: for n = 2 only α_1 is filtered.
    pub fn paper() -> Self {
        Self {
            c: vec![22.0, 25.0],
            sigma: vec![3.0, 2.0],
            k: vec![6.0, 6.0],
            r1: vec![2.0, 5.0],
            r2: vec![2.0, 3.0],
            r3: vec![1.0],
            p_bar: 2.0,
            eps_lambda: 1e-4,
            eta0: vec![5.0],
            eta1: vec![1.0],
            sigma_n1: 3.0,
            k_n1: 6.0,
            m1: 15.0,
            b1: 20.0,
            gamma1: 0.25,
            phi0: 5.0,
            theta0: vec![0.8, 0.8],
            phi_hat0: 0.8,
            big_phi0: vec![0.0, 0.0],
            lambda0: vec![0.0],
            xi1_init: Xi1Init::Match,
            eta1_0: 0.0,
            fuzzy: FuzzyParams {
                centres: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
                width: 4.0,
            },
            etm: EtmParams {
                m1: 2.0,
                delta1: 0.15,
                mu1: 0.5,
                mu2: 1.5,
                fixed_mu: 1.5,
                relative_delta: 0.15,
                relative_mu: 0.5,
            },
            baseline: BaselineParams {
                assumed_gain: 0.5,
                c: None,
            },
            mechanisms: Mechanisms::default(),
        }
    }

    /// Anything may move but Φ(0) = 0, so the Nussbaum gain finds the control direction by
    /// itself. Found by `cpsloop search --space tuned` (300 candidates, then 200 of local
    /// refinement, each on a 9×9 grid of x(0) over [−2, 2]² under the paper attack); every
    /// departure from a printed value is ablated in docs/REPRODUCTION.md.
    pub fn tuned() -> Self {
        let mut p = Self::paper();
        p.c = vec![0.5737, 1.311];
        p.gamma1 = 0.005464;
        p.phi0 = 1.239;
        p.eta0 = vec![37.22];
        p.eta1 = vec![7.138];
        p.fuzzy.width = 2.315;
        p.etm.m1 = 1.079;
        p.etm.delta1 = 0.1056;
        p.etm.mu1 = 0.08273;
        p.etm.mu2 = 0.8530;
        // Thresholds of the comparison strategies (`relative`, `fixed`): not searched.
        p.etm.relative_delta = 0.3;
        p.etm.relative_mu = 0.04;
        p.etm.fixed_mu = 0.04;
        p
    }

    /// Every number the paper prints kept; only what it leaves unprinted chosen: Φ(0), the
    /// fuzzy rule centres and width, ε_Λ, η_1(0) and Λ_1(0). Found by `cpsloop search --space
    /// paper-free --no-screen` (300 candidates, each on a 9×9 grid of x(0) over [−2, 2]²); the
    /// best still diverges from 12 of the 81 starts (docs/REPRODUCTION.md).
    pub fn paper_free() -> Self {
        let mut p = Self::paper();
        p.big_phi0 = vec![1.617, 5.065];
        p.fuzzy = FuzzyParams {
            centres: vec![-7.014, -0.8439, 0.0, 3.753, 0.7615],
            width: 3.155,
        };
        p.eps_lambda = 0.02832;
        p.eta1_0 = -1.965;
        p.lambda0 = vec![1.735];
        p
    }

    /// The non-resilient baseline's own parameters, found by the same search and budget as
    /// the resilient presets (docs/REPRODUCTION.md).
    pub fn baseline_tuned() -> Self {
        let mut p = Self::paper();
        p.baseline = BaselineParams {
            assumed_gain: 0.9041,
            c: Some(vec![1.912, 6.511]),
        };
        p.k = vec![6.0, 2.269];
        p.eta0 = vec![6.352];
        p.eta1 = vec![74.94];
        p.fuzzy.width = 1.614;
        p.etm.m1 = 1.595;
        p.etm.delta1 = 0.7402;
        p.etm.mu1 = 0.007541;
        p.etm.mu2 = 2.544;
        p
    }

    /// A built-in preset by name.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::paper()),
            "paper-free" => Some(Self::paper_free()),
            "tuned" => Some(Self::tuned()),
            "baseline-tuned" => Some(Self::baseline_tuned()),
            _ => None,
        }
    }

    /// q = (2p̄ − 1)/(2p̄ + 1) of (7).
    pub fn q(&self) -> f64 {
        (2.0 * self.p_bar - 1.0) / (2.0 * self.p_bar + 1.0)
    }
}
