//! `ihc mortar`: the mortar laws over a temperature sweep, as a table, a CSV and a PNG.
//!
//! Pure functions from arguments to rows and text; `main` does the file I/O.

use crate::cli::MortarArgs;
use mortar_model::{MortarLaw, MortarState, PaperLaw, PaperLawParams};
use std::fmt::Write as _;

/// A user error in the arguments or the parameter file: one line, exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

/// One temperature of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct ReportRow {
    /// The mortar state at the report's coordination number.
    pub state: MortarState,
    /// Bond stiffness per area K = E*/L at the reference length (eq. 3), Pa/m.
    pub stiffness_per_area: f64,
}

/// The whole report.
#[derive(Debug, Clone)]
pub struct Report {
    /// Reference bond length, m.
    pub bond_length: f64,
    /// Coordination number of φ and ζ.
    pub coordination: f64,
    /// One row per temperature, ascending.
    pub rows: Vec<ReportRow>,
}

/// The temperatures `from, from + step, …` up to `to` (included within 1e-9·step).
pub fn sweep(from: f64, to: f64, step: f64) -> Result<Vec<f64>, UsageError> {
    for (name, v) in [("--from", from), ("--to", to), ("--step", step)] {
        if !v.is_finite() {
            return Err(UsageError(format!("{name} {v} is not a finite number")));
        }
    }
    if step <= 0.0 {
        return Err(UsageError(format!("--step {step} must be > 0")));
    }
    if to < from {
        return Err(UsageError(format!(
            "--to {to} must not be below --from {from}"
        )));
    }
    let n = ((to - from) / step + 1e-9).floor();
    if n > 100_000.0 {
        return Err(UsageError(format!(
            "--from {from} --to {to} --step {step} gives {n} temperatures; at most 100000"
        )));
    }
    // from + i·step, not repeated addition, so that 10 °C steps land on 10 °C exactly
    Ok((0..=n as usize).map(|i| from + i as f64 * step).collect())
}

/// Reads the law from an optional TOML parameter text.
pub fn law_from_toml(text: Option<&str>) -> Result<PaperLaw, UsageError> {
    match text {
        None => Ok(PaperLaw::paper()),
        Some(t) => {
            let params: PaperLawParams = toml::from_str(t)
                .map_err(|e| UsageError(format!("parameter file: {}", one_line(&e.to_string()))))?;
            PaperLaw::new(params).map_err(|e| UsageError(format!("parameter file: {e}")))
        }
    }
}

/// Evaluates the law over the sweep.
pub fn build(args: &MortarArgs, law: &PaperLaw) -> Result<Report, UsageError> {
    let temps = sweep(args.from, args.to, args.step)?;
    if !(args.coordination.is_finite() && args.coordination >= 0.0) {
        return Err(UsageError(format!(
            "--coordination {} must be finite and >= 0",
            args.coordination
        )));
    }
    if !(args.bond_length.is_finite() && args.bond_length > 0.0) {
        return Err(UsageError(format!(
            "--bond-length {} must be finite and > 0 (metres)",
            args.bond_length
        )));
    }
    let mut rows = Vec::with_capacity(temps.len());
    for t in temps {
        let state = law
            .state(t, args.coordination)
            .map_err(|e| UsageError(e.to_string()))?;
        let stiffness_per_area = state
            .stiffness_per_area(args.bond_length)
            .map_err(|e| UsageError(e.to_string()))?;
        rows.push(ReportRow {
            state,
            stiffness_per_area,
        });
    }
    Ok(Report {
        bond_length: args.bond_length,
        coordination: args.coordination,
        rows,
    })
}

/// The same sweep sampled at 301 temperatures, for smooth curves in the plot.
pub fn build_dense(args: &MortarArgs, law: &PaperLaw) -> Result<Report, UsageError> {
    let span = args.to - args.from;
    let dense = MortarArgs {
        step: if span > 0.0 { span / 300.0 } else { 1.0 },
        params: None,
        out: args.out.clone(),
        ..*args
    };
    build(&dense, law)
}

/// The table printed to the terminal (paper units: MPa, MPa/m, degrees).
pub fn table(report: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Mortar laws of Zhou et al. (2018); K at L = {} mm, φ and ζ at n_c = {}",
        report.bond_length * 1e3,
        report.coordination
    );
    let _ = writeln!(
        s,
        "{:>7} {:>12} {:>12} {:>12} {:>10} {:>8} {:>8} {:>7}",
        "T [°C]", "E* [MPa]", "K [MPa/m]", "σ̄_c [MPa]", "ε_r [-]", "φ_t [°]", "φ [°]", "ζ [-]"
    );
    for r in &report.rows {
        let st = &r.state;
        let _ = writeln!(
            s,
            "{:>7.1} {:>12.5e} {:>12.5e} {:>12.5e} {:>10.6} {:>8.3} {:>8.3} {:>7.4}",
            st.temperature_c,
            st.modulus / 1e6,
            r.stiffness_per_area / 1e6,
            st.effective_strength / 1e6,
            st.critical_strain,
            st.friction_angle_t.to_degrees(),
            st.friction_angle_deg(),
            st.radius_ratio
        );
    }
    s
}

/// The CSV file (SI units, names carry the unit; angles in degrees).
pub fn csv(report: &Report) -> String {
    let mut s = String::from(
        "temperature_c,modulus_pa,stiffness_per_area_pa_per_m,tensile_strength_pa,critical_strain,effective_strength_pa,strength_limit,friction_angle_t_deg,friction_angle_deg,cohesion_pa,radius_ratio,coordination,bond_length_m\n",
    );
    for r in &report.rows {
        let st = &r.state;
        let _ = writeln!(
            s,
            "{},{:e},{:e},{:e},{:e},{:e},{},{},{},{:e},{},{},{}",
            st.temperature_c,
            st.modulus,
            r.stiffness_per_area,
            st.tensile_strength,
            st.critical_strain,
            st.effective_strength,
            match st.strength_limit {
                mortar_model::StrengthLimit::Stress => "stress",
                mortar_model::StrengthLimit::Strain => "strain",
            },
            st.friction_angle_t.to_degrees(),
            st.friction_angle_deg(),
            st.cohesion,
            st.radius_ratio,
            report.coordination,
            report.bond_length
        );
    }
    s
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> MortarArgs {
        MortarArgs {
            from: -10.0,
            to: 160.0,
            step: 10.0,
            coordination: 6.0,
            bond_length: 0.01,
            params: None,
            out: "out".into(),
        }
    }

    #[test]
    fn default_sweep_has_18_exact_temperatures() {
        let t = sweep(-10.0, 160.0, 10.0).unwrap();
        assert_eq!(t.len(), 18);
        assert_eq!(t[0], -10.0);
        assert_eq!(t[7], 60.0);
        assert_eq!(t[17], 160.0);
        // a step that does not land on `to` stops below it
        assert_eq!(sweep(0.0, 1.0, 0.3).unwrap().len(), 4);
    }

    #[test]
    fn bad_sweeps_are_usage_errors() {
        assert!(sweep(10.0, 0.0, 1.0).is_err());
        assert!(sweep(0.0, 10.0, 0.0).is_err());
        assert!(sweep(0.0, 10.0, -1.0).is_err());
        assert!(sweep(f64::NAN, 10.0, 1.0).is_err());
        assert!(sweep(0.0, 1e9, 1e-3).is_err());
    }

    #[test]
    fn report_values_follow_the_law() {
        let r = build(&args(), &PaperLaw::paper()).unwrap();
        let at60 = &r.rows[7];
        // E*(60 °C) = 13 664 MPa·e^(−8.1) = 4.147558782709628 MPa; K = E*/0.01 m
        assert!((at60.state.modulus - 4_147_558.782_709_628).abs() < 1e-6);
        assert!((at60.stiffness_per_area - 414_755_878.270_962_8).abs() < 1e-4);
        let text = table(&r);
        assert!(text.contains("60.0"));
        let csv = csv(&r);
        assert_eq!(csv.lines().count(), 19); // header + 18 temperatures
        assert!(
            csv.lines()
                .nth(8)
                .unwrap()
                .starts_with("60,4.1475587827096")
        );
    }

    #[test]
    fn sweep_leaving_the_validity_range_is_refused() {
        let mut a = args();
        a.from = -30.0;
        let e = build(&a, &PaperLaw::paper()).unwrap_err();
        assert!(
            e.0.contains("-30") && e.0.contains("validity range"),
            "{}",
            e.0
        );
    }

    #[test]
    fn parameter_files_are_validated() {
        let law = law_from_toml(Some("[modulus]\ne0 = 1.0e10\nalpha_per_c = 0.1\n")).unwrap();
        assert_eq!(law.params().modulus.e0, 1.0e10);
        let e = law_from_toml(Some("[radius]\nzeta0 = -1.0\ns = 0.06\n")).unwrap_err();
        assert!(e.0.contains("radius.zeta0"), "{}", e.0);
        assert!(!e.0.contains('\n'));
        assert!(law_from_toml(Some("[modulus]\nbogus = 1\n")).is_err());
    }
}
