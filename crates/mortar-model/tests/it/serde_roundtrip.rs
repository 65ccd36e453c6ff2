//! Parameters survive a serde round trip (JSON and TOML), partial files take the paper's
//! defaults, and deserialisation validates.

use mortar_model::{CohesionLaw, PaperLaw, PaperLawParams};

#[test]
fn json_roundtrip_is_exact() {
    let mut p = PaperLawParams::default();
    p.modulus.e0 = 1.234_567_890_123e10;
    p.cohesion = CohesionLaw::RatioOfTensile { ratio: 0.8 };
    p.radius.zeta0 = 0.075;
    let law = PaperLaw::new(p).unwrap();
    let text = serde_json::to_string(&law).unwrap();
    let back: PaperLaw = serde_json::from_str(&text).unwrap();
    assert_eq!(back, law);
}

#[test]
fn toml_roundtrip_and_partial_file() {
    let law = PaperLaw::paper();
    let text = toml::to_string(&law).unwrap();
    let back: PaperLaw = toml::from_str(&text).unwrap();
    assert_eq!(back, law);

    // a partial file: only the cohesion is set, the rest is Table 3
    let partial: PaperLaw = toml::from_str(
        r#"
        [cohesion]
        kind = "constant"
        cohesion = 150000.0
        "#,
    )
    .unwrap();
    assert_eq!(
        partial.params().cohesion,
        CohesionLaw::Constant {
            cohesion: 150_000.0
        }
    );
    assert_eq!(partial.params().modulus, PaperLawParams::default().modulus);
}

#[test]
fn deserialising_validates_and_refuses_unknown_fields() {
    let bad = r#"{ "radius": { "zeta0": -0.06, "s": 0.06 } }"#;
    let err = serde_json::from_str::<PaperLaw>(bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("radius.zeta0"), "{err}");
    let typo = r#"{ "modulus": { "e0": 1e10, "alpha": 0.1 } }"#;
    assert!(serde_json::from_str::<PaperLaw>(typo).is_err());
}
