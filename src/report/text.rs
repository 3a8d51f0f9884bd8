//! The reports as text for a terminal: what each command prints without `--json`.
//! Units are stated on every line.

use std::fmt::{self, Display, Formatter};

use super::{
    BenchReport, EvalReport, IkReport, PlanReport, SelfMotionReport, SweepReport, SweepRow,
    TorqueReport, TrackReport,
};
use crate::fom::Measure;

impl Display for BenchReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        writeln!(f, "{} ({} joints)", self.robot, self.dof)?;
        writeln!(f, "{:<26} {:>12} {:>12}", "kernel", "ns/call", "x naive fk")?;
        for k in &self.order {
            let t = &self.kernels[k];
            writeln!(f, "{k:<26} {:>12.1} {:>12.3}", t.ns, t.ratio_to_baseline)?;
        }
        Ok(())
    }
}

impl Display for IkReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        let r = self.redundancy;
        let what = if r == 0 {
            "posture"
        } else {
            "self-motion component"
        };
        let n = self.solutions.len();
        let target: Vec<String> = self.goal.position.iter().map(|v| v.to_string()).collect();
        writeln!(
            f,
            "{}: {n} {what}{} for ({}) (r = {r})",
            self.robot,
            if n == 1 { "" } else { "s" },
            target.join(", ")
        )?;
        locked_line(f, &self.locked)?;
        if let Some(psi) = self.arm_angle {
            writeln!(f, "  arm angle held at {psi} rad")?;
        }
        if r > 0 {
            writeln!(
                f,
                "  (r = {r}: each solution below is one configuration on a distinct {r}-dimensional self-motion component)"
            )?;
        }
        for s in &self.solutions {
            let q: Vec<String> = s.q.iter().map(|v| format!("{v:8.4}")).collect();
            writeln!(
                f,
                "  {}: q [{}] ({})  sigma_min {:.4}",
                s.component,
                q.join(" "),
                self.joint_units,
                s.sigma_min
            )?;
        }
        writeln!(f, "{}", self.search)
    }
}

/// `  locked: joint 3 (name) = 0.5` for the held joints (nothing when none is).
fn locked_line(f: &mut Formatter, locked: &[super::LockReport]) -> fmt::Result {
    if locked.is_empty() {
        return Ok(());
    }
    let held: Vec<String> = locked
        .iter()
        .map(|l| format!("joint {} ({}) = {}", l.joint, l.name, l.value))
        .collect();
    writeln!(f, "  locked: {}", held.join(", "))
}

impl Display for super::SearchSummary {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        if self.solver == crate::ik::Solver::MultiStart.name() {
            write!(
                f,
                "  solver: {} ({} starts; {} found by one start only, about {:.1} more may be missing)",
                self.solver, self.starts, self.found_once, self.estimated_missing
            )
        } else {
            write!(f, "  solver: {}", self.solver)
        }
    }
}

impl Display for SelfMotionReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        writeln!(
            f,
            "{}: {} self-motion component{} at {:?} (r = {})",
            self.design,
            self.components,
            if self.components == 1 { "" } else { "s" },
            self.point,
            self.redundancy
        )?;
        locked_line(f, &self.locked)?;
        for (k, c) in self.self_motion.iter().enumerate() {
            writeln!(
                f,
                "  {k}: {} points, closed {}, length {}, sigma_min {} .. {}, free fraction {:.3}, singular crossings {}",
                c.points,
                c.closed.unwrap_or(false),
                c.length.map_or("-".to_string(), |v| format!("{v:.4}")),
                serde_json::json!(c.sigma_min.min),
                serde_json::json!(c.sigma_min.max),
                c.free_fraction,
                c.singular_crossings.unwrap_or(0),
            )?;
            if let Some([lo, hi]) = c.held_range {
                let j = self.held_joint.unwrap_or(0);
                writeln!(f, "     held joint {j} from {lo:.4} to {hi:.4}")?;
            }
            if let Some([lo, hi]) = c.arm_angle_range {
                writeln!(f, "     arm angle from {lo:.4} to {hi:.4} rad")?;
            }
        }
        if let Some(k) = self.closed_form_components {
            writeln!(f, "  closed form (planar 3R): {k} components")?;
        }
        writeln!(f, "{}", self.search)
    }
}

fn measure_line(f: &mut Formatter, name: &str, m: &Measure, unit: &str) -> fmt::Result {
    writeln!(
        f,
        "  {name:<24} {:>12.5} ± {:<10.5} {unit}",
        m.value, m.error
    )
}

impl Display for EvalReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        let (g, u, fig) = (&self.grid, self.grid.unit, &self.figures);
        writeln!(
            f,
            "{}: {} nodes {:.4} m apart ({} per axis); errors from the two finest levels",
            self.design, g.nodes, g.cell, g.resolution
        )?;
        measure_line(f, "W0", &fig.w0, u)?;
        measure_line(f, "W_free", &fig.w_free, u)?;
        measure_line(f, "excluded", &fig.excluded, u)?;
        measure_line(f, "occupied", &fig.occupied, u)?;
        let eps = fig.eps;
        measure_line(
            f,
            &format!("singular_interior({eps})"),
            &fig.singular_interior,
            u,
        )?;
        measure_line(f, &format!("singular_trap({eps})"), &fig.singular_trap, u)?;
        for o in &fig.obstacles {
            writeln!(f, "  {}:", o.name)?;
            measure_line(f, "  shadow (within reach)", &o.shadow, u)?;
            measure_line(f, "  reach_behind_area", &o.reach_behind_area, u)?;
            measure_line(f, "  reach_behind_depth", &o.reach_behind_depth, "m")?;
        }
        if let Some(s) = &fig.dexterity.sigma_min {
            writeln!(
                f,
                "  best sigma_min over W_free: median {:.4}, p10 {:.4}, min {:.4}",
                s.median, s.p10, s.min
            )?;
        }
        writeln!(
            f,
            "  self-motion components per W0 cell: {:?}",
            fig.self_motion.components_histogram
        )
    }
}

impl Display for TrackReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        let n = self.cycles.len();
        writeln!(
            f,
            "{} along {} by {}: {} after {n} cycle{}",
            self.design,
            self.path,
            self.method,
            self.status,
            if n == 1 { "" } else { "s" }
        )?;
        let d = &self.status_detail;
        match (d.status, d.t) {
            ("algorithmic_singularity", Some(t)) => writeln!(
                f,
                "  algorithmic singularity at t = {t:.4} s (scaled det {:.3e})",
                d.det.unwrap_or(f64::NAN)
            )?,
            ("failed", Some(t)) => writeln!(
                f,
                "  failed at t = {t:.4} s: {}",
                d.message.as_deref().unwrap_or("")
            )?,
            _ => {}
        }
        for (k, c) in self.cycles.iter().enumerate() {
            writeln!(
                f,
                "  cycle {}: drift {:.3e} (rad, m), cost {:.6} rad^2/s",
                k + 1,
                c.drift_norm,
                c.cost
            )?;
        }
        writeln!(f, "  cost {:.6} rad^2/s", self.cost)?;
        let e = &self.max_tracking_error;
        writeln!(
            f,
            "  max tracking error {:.3e} m, {:.3e} rad",
            e.position, e.orientation
        )?;
        writeln!(f, "  min sigma_min {:.4e} (unit-free)", self.min_sigma_min)?;
        if let Some(c) = self.min_clearance {
            writeln!(f, "  min clearance {c:.4} m")?;
        }
        for v in &self.limit_violations {
            writeln!(
                f,
                "  limit violation: joint {} ({}) {} by {:.3e} at t = {:.4} s",
                v.joint, v.name, v.kind, v.amount, v.t
            )?;
        }
        let q: Vec<String> = self.q_final.iter().map(|v| format!("{v:.6}")).collect();
        writeln!(f, "  q_final [{}] (rad, m)", q.join(", "))
    }
}

impl Display for PlanReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        let n = self.solutions.len();
        writeln!(
            f,
            "{} along {}: {} boundary value problem, {n} solution{} ({} formulation)",
            self.design,
            self.path,
            self.bvp,
            if n == 1 { "" } else { "s" },
            self.formulation
        )?;
        for (k, s) in self.solutions.iter().enumerate() {
            let q: Vec<String> = s.q_start.iter().map(|v| format!("{v:.4}")).collect();
            writeln!(
                f,
                "  {}: cost {:.6} rad^2/s, start [{}] (rad, m), |qdot(T)| {:.3e} rad/s, tracking {:.1e} m",
                k + 1,
                s.cost,
                q.join(", "),
                s.qdot_end.iter().map(|x| x * x).sum::<f64>().sqrt(),
                s.max_tracking_error.position
            )?;
            if let Some(c) = s.min_clearance {
                writeln!(f, "     min clearance {c:.4} m")?;
            }
        }
        let per = if self.bvp == "periodic" {
            " per cycle (settled orbit)"
        } else {
            ""
        };
        writeln!(f, "  pinv cost {:.6} rad^2/s{per}", self.pinv_cost)?;
        if let Some(c) = self.transcription_cost {
            writeln!(f, "  direct transcription cost {c:.6} rad^2/s")?;
        }
        Ok(())
    }
}

impl Display for TorqueReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        let why = self
            .message
            .as_ref()
            .map(|m| format!(" ({m})"))
            .unwrap_or_default();
        writeln!(
            f,
            "{} along {}: {} -> {}{why}",
            self.design, self.path, self.method, self.status
        )?;
        writeln!(
            f,
            "  integral of |tau|^2 dt  {:.6e} N^2 m^2 s",
            self.int_tau2
        )?;
        writeln!(
            f,
            "  peak |tau_i|            {:.4} N m ({:.3} of the effort limit)",
            self.peak_tau, self.peak_tau_ratio
        )?;
        writeln!(f, "  |qdot| at the end       {:.4e} rad/s", self.final_qdot)?;
        writeln!(
            f,
            "  max tracking error      {:.3e} m",
            self.max_tracking_error
        )?;
        if let Some(c) = self.min_clearance {
            writeln!(f, "  min clearance           {c:.4} m")?;
        }
        match self.unstable_at {
            Some(t) => writeln!(f, "  unstable from t = {t:.4} s")?,
            None => writeln!(f, "  stable throughout")?,
        }
        for e in &self.events {
            writeln!(f, "  {} at t = {:.4} s ({})", e.kind, e.t, e.detail)?;
        }
        if let Some(g) = &self.global {
            let shooting = if g.shooting_converged {
                format!("converged on {} segment(s)", g.segments)
            } else {
                "did not converge".to_string()
            };
            writeln!(
                f,
                "  direct transcription {:.6e} N^2 m^2 s; shooting {shooting} (phiddot(0) = {:.6}, phidddot(0) = {:.6}, end residual {:.1e})",
                g.transcription_cost, g.phi_ddot0, g.phi_dddot0, g.residual
            )?;
            for s in &g.starts {
                writeln!(
                    f,
                    "    start from {}: {:.6e} ({})",
                    s.method, s.int_tau2, s.status
                )?;
            }
        }
        Ok(())
    }
}

impl Display for SweepReport {
    fn fmt(&self, f: &mut Formatter) -> fmt::Result {
        writeln!(
            f,
            "{} from its start toward the end of {} ({} s moves)",
            self.design, self.path, self.duration
        )?;
        writeln!(
            f,
            "{:>8} {:>7} {:>9} {:>14} {:>10} {:>12} {:>11}",
            "L (m)", "method", "status", "int tau^2", "peak/lim", "|qdot(T)|", "unstable at"
        )?;
        for row in &self.rows {
            match row {
                SweepRow::Done { report: r, length } => writeln!(
                    f,
                    "{length:>8.3} {:>7} {:>9} {:>14.6e} {:>10.3} {:>12.4e} {:>11}",
                    r.method,
                    r.status,
                    r.int_tau2,
                    r.peak_tau_ratio,
                    r.final_qdot,
                    r.unstable_at
                        .map(|t| format!("{t:.4} s"))
                        .unwrap_or_else(|| "-".into())
                )?,
                SweepRow::Failed {
                    method,
                    message,
                    length,
                    ..
                } => writeln!(f, "{length:>8.3} {method:>7} failed: {message}")?,
            }
        }
        writeln!(
            f,
            "(int tau^2 in N^2 m^2 s, peak |tau_i| / effort limit, |qdot(T)| in rad/s)"
        )
    }
}
