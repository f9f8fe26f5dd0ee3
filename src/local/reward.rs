//! The reward of QDWA, Eq. 17-22 (Section 3.2.2).
//!
//! - Eq. 17, target approach: `R1 = k1 (d_old - d_new)`, positive when the
//!   robot gets closer to the local goal. The paper's plain text prints
//!   `k1 (d_new - d_old)`, which would reward moving away while the text calls
//!   R1 a "target-approaching reward"; we follow the restatement in
//!   `equations.md` (positive when approaching).
//! - Eq. 18, motion stability, only when no obstacle is sensed:
//!   `R2 = k2 (1 - |v_new - v_old|) + kt (1 - |omega_new - omega_old|)`.
//! - Eq. 19, trajectory optimisation:
//!   `R3 = k3 exp(-sigma (Q_new - Q_old)) - kt |theta_new - theta_old|`, with
//!   `Q` a cost of the motion state chosen by
//!   [`TrajectoryValue`](crate::local::qdwa_params::TrajectoryValue); the
//!   exponent is clamped to at most 50 so the reward stays finite.
//! - Eq. 20, turning penalty: `R4 = -k4 dt - kt |omega_new - omega_old|`.
//! - Eq. 21, obstacle penalty: `R5 = -k5 exp(-(d - d_safe))`, `d` the
//!   clearance to the nearest obstacle (known map or sensed).
//! - Eq. 22: `R = R1 + R2 + R3 + R4 + R5`.

use crate::local::{QdwaParams, wrap_angle};

/// What one control cycle changed: the inputs of Eq. 17-21.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Transition {
    /// Distance to the local goal before the step, metres.
    pub d_old: f64,
    /// Distance to the same local goal after the step, metres.
    pub d_new: f64,
    /// Linear speed before the step, m/s.
    pub v_old: f64,
    /// Linear speed after the step, m/s.
    pub v_new: f64,
    /// Angular speed before the step, rad/s.
    pub omega_old: f64,
    /// Angular speed after the step, rad/s.
    pub omega_new: f64,
    /// Heading before the step, radians.
    pub theta_old: f64,
    /// Heading after the step, radians.
    pub theta_new: f64,
    /// The trajectory cost `Q_old` of Eq. 19.
    pub q_old: f64,
    /// The trajectory cost `Q_new` of Eq. 19.
    pub q_new: f64,
    /// Whether an obstacle was sensed (R2 applies only when none was).
    pub obstacle_sensed: bool,
    /// Clearance `d` to the nearest obstacle after the step, metres.
    pub clearance: f64,
    /// The step `dt`, seconds.
    pub dt: f64,
}

/// The five reward terms and their sum.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reward {
    /// Eq. 17, target approach.
    pub r1: f64,
    /// Eq. 18, motion stability (0 with an obstacle sensed).
    pub r2: f64,
    /// Eq. 19, trajectory optimisation.
    pub r3: f64,
    /// Eq. 20, turning and time penalty.
    pub r4: f64,
    /// Eq. 21, obstacle penalty.
    pub r5: f64,
}

impl Reward {
    /// Eq. 22: `R = R1 + R2 + R3 + R4 + R5`.
    pub fn total(&self) -> f64 {
        self.r1 + self.r2 + self.r3 + self.r4 + self.r5
    }
}

/// Eq. 17-21 for one transition. Non-finite inputs give non-finite terms
/// only where they enter; callers pass finite simulator values.
pub fn reward(p: &QdwaParams, t: &Transition) -> Reward {
    let dv = (t.v_new - t.v_old).abs();
    let domega = (t.omega_new - t.omega_old).abs();
    let dtheta = wrap_angle(t.theta_new - t.theta_old).abs();
    let r1 = p.k1 * (t.d_old - t.d_new);
    let r2 = if t.obstacle_sensed {
        0.0
    } else {
        p.k2 * (1.0 - dv) + p.kt * (1.0 - domega)
    };
    let r3 = p.k3 * (-p.sigma * (t.q_new - t.q_old)).min(50.0).exp() - p.kt * dtheta;
    let r4 = -p.k4 * t.dt - p.kt * domega;
    let r5 = -p.k5 * (-(t.clearance - p.d_safe)).min(50.0).exp();
    Reward { r1, r2, r3, r4, r5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Transition {
        Transition {
            d_old: 5.0,
            d_new: 4.8,
            v_old: 1.0,
            v_new: 1.0,
            omega_old: 0.1,
            omega_new: 0.1,
            theta_old: 0.3,
            theta_new: 0.3,
            q_old: 0.0,
            q_new: 0.0,
            obstacle_sensed: false,
            clearance: 4.0,
            dt: 0.1,
        }
    }

    #[test]
    fn terms_follow_eq_17_to_21() {
        let p = QdwaParams::default();
        let r = reward(&p, &base());
        assert!((r.r1 - p.k1 * 0.2).abs() < 1e-12);
        assert!((r.r2 - (p.k2 + p.kt)).abs() < 1e-12);
        assert!((r.r3 - p.k3).abs() < 1e-12);
        assert!((r.r4 + p.k4 * 0.1).abs() < 1e-12);
        assert!((r.r5 + p.k5 * (-(4.0 - p.d_safe)).exp()).abs() < 1e-12);
        assert!((r.total() - (r.r1 + r.r2 + r.r3 + r.r4 + r.r5)).abs() < 1e-12);
    }

    #[test]
    fn approaching_is_rewarded_and_receding_penalised() {
        let p = QdwaParams::default();
        assert!(reward(&p, &base()).r1 > 0.0);
        let away = Transition {
            d_new: 5.2,
            ..base()
        };
        assert!(reward(&p, &away).r1 < 0.0);
    }

    #[test]
    fn stability_applies_only_without_obstacles_and_changes_cost() {
        let p = QdwaParams::default();
        let sensed = Transition {
            obstacle_sensed: true,
            ..base()
        };
        assert_eq!(reward(&p, &sensed).r2, 0.0);
        let jerky = Transition {
            v_new: 1.2,
            omega_new: 0.3,
            theta_new: 0.35,
            ..base()
        };
        let (a, b) = (reward(&p, &base()), reward(&p, &jerky));
        assert!(b.r2 < a.r2 && b.r3 < a.r3 && b.r4 < a.r4);
        // Eq. 18 with dv = domega = 0.2: k2 (1 - 0.2) + kt (1 - 0.2).
        assert!((b.r2 - 0.8 * (p.k2 + p.kt)).abs() < 1e-12, "{}", b.r2);
    }

    #[test]
    fn lower_trajectory_cost_and_more_clearance_are_better() {
        let p = QdwaParams::default();
        let better = Transition {
            q_new: -0.5,
            ..base()
        };
        assert!(reward(&p, &better).r3 > reward(&p, &base()).r3);
        let close = Transition {
            clearance: 0.1,
            ..base()
        };
        assert!(reward(&p, &close).r5 < reward(&p, &base()).r5);
        let huge = Transition {
            q_new: -1e9,
            clearance: -1e9,
            ..base()
        };
        assert!(reward(&p, &huge).total().is_finite());
    }

    #[test]
    fn heading_change_wraps() {
        let p = QdwaParams::default();
        let wrap = Transition {
            theta_old: 3.1,
            theta_new: -3.1,
            ..base()
        };
        let r = reward(&p, &wrap);
        assert!((r.r3 - (p.k3 - p.kt * (2.0 * std::f64::consts::PI - 6.2))).abs() < 1e-9);
    }

    /// Eq. 19 rewards the change of the trajectory cost, `q_new - q_old`:
    /// the same change from another cost gives the same term, a fall of
    /// 0.2 `k3 e^{0.2 sigma}`.
    #[test]
    fn the_trajectory_term_follows_the_change_of_the_cost() {
        let p = QdwaParams::default();
        let fall = |q_old: f64| {
            reward(
                &p,
                &Transition {
                    q_old,
                    q_new: q_old - 0.2,
                    ..base()
                },
            )
            .r3
        };
        let want = p.k3 * (0.2 * p.sigma).exp();
        for q_old in [0.0, 0.3, -0.7] {
            assert!(
                (fall(q_old) - want).abs() < 1e-12,
                "{q_old}: {}",
                fall(q_old)
            );
        }
    }
}
