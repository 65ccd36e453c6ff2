//! The mortar bond in the paper's four compaction cases.
//!
//! Zhou et al. (2018) compact a porous-asphalt layer at 60 °C and at 120 °C, each with and
//! without induction heating, which lifts the surface to about 90 °C and 142 °C. This
//! program asks the paper's mortar law (eqs. 2–12, Tables 2–3) what a bond between two
//! 10 mm stones looks like in each case, at a loose (n_c = 3) and a dense (n_c = 6)
//! skeleton, and shows how much induction softens and weakens the mortar:
//!
//! - eq. (2)–(3): stiffness per area K = E*/L with L = 10 mm;
//! - eq. (5): effective tensile strength σ̄_c;
//! - eq. (8) and Mohr–Coulomb: shear strength at 100 kPa of compression;
//! - eq. (12): bond radius r_c = ε·ζ0·R̄ with R̄ = 5 mm.
//!
//! Then it calibrates eq. (1) from a short compression series, as the paper does from its
//! Fig. 5. Run with `cargo run -p mortar-model --example induction_cases`.

use mortar_model::{AirVoidLaw, MortarLaw, PaperLaw};

fn main() -> Result<(), mortar_model::MortarError> {
    let law = PaperLaw::paper();
    let cases = [
        ("Case 1: 60 °C, no induction", 60.0),
        ("Case 2: 60 °C + induction (surface)", 90.0),
        ("Case 3: 120 °C, no induction", 120.0),
        ("Case 4: 120 °C + induction (surface)", 142.0),
    ];
    let (length, radius, compression) = (0.010, 0.005, 100e3);
    println!(
        "{:<38} {:>4} {:>12} {:>12} {:>12} {:>9}",
        "case", "n_c", "K [Pa/m]", "σ̄_c [Pa]", "τ_c [Pa]", "r_c [mm]"
    );
    for (name, t) in cases {
        for nc in [3.0, 6.0] {
            let s = law.state(t, nc)?;
            println!(
                "{:<38} {:>4} {:>12.4e} {:>12.4e} {:>12.4e} {:>9.4}",
                name,
                nc,
                s.stiffness_per_area(length)?,
                s.effective_strength,
                s.shear_strength(compression)?,
                s.bond_radius(radius)? * 1e3
            );
        }
    }
    // Induction's effect at the surface: the ratio of stiffness with and without it.
    let soften = |t0: f64, t1: f64| -> Result<f64, mortar_model::MortarError> {
        Ok(law.state(t1, 6.0)?.modulus / law.state(t0, 6.0)?.modulus)
    };
    println!(
        "\ninduction divides the surface modulus by {:.0} at 60 °C and by {:.0} at 120 °C",
        1.0 / soften(60.0, 90.0)?,
        1.0 / soften(120.0, 142.0)?
    );

    // Eq. (1) from a compression series: (mean coordination, air voids).
    let series = [
        (2.4, 0.219),
        (2.8, 0.207),
        (3.1, 0.199),
        (3.5, 0.188),
        (3.9, 0.176),
    ];
    let fit = AirVoidLaw::fit(&series)?;
    println!(
        "eq. (1) fit: n = {:.4} {:+.4}·n_c (R² = {:.4}); 20 % air voids at n_c = {:.2}",
        fit.law.n0,
        fit.law.a,
        fit.r_squared,
        fit.law.coordination_for(0.20)?
    );
    Ok(())
}
