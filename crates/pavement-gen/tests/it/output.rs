//! Specimen files and the eq. (1) calibration.

use pavement_gen::calibrate::{CalibrationOptions, calibrate, fit_eq1};
use pavement_gen::io::{from_bytes, polyhedra_vtu, to_bytes};
use pavement_gen::{MixDesign, PackOptions, PavementError, Slab, StoneModel, pack};

fn small(model: StoneModel) -> pavement_gen::Packed {
    let slab = Slab::new(0.05, 0.05, 0.04, 0.20, 0.25).unwrap();
    let o = PackOptions {
        settle_steps: 1000,
        ..Default::default()
    };
    pack(&MixDesign::pa_0_16(), &slab, model, 4, &o, &mut |_| {}).unwrap()
}

#[test]
fn binary_file_round_trips_bit_for_bit_and_refuses_damage() {
    let p = small(StoneModel::Clumps { pebbles: 2 });
    let s = &p.specimen;
    let bytes = to_bytes(s).unwrap();
    let back = from_bytes(&bytes).unwrap();
    assert_eq!(&back, s);
    for i in 0..s.stones.len() {
        let (a, b) = (s.orientation[i].coords, back.orientation[i].coords);
        assert!(
            a.iter()
                .zip(b.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
    // 76 bytes per stone after the header.
    let header = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 16 + header + 8 + 76 * s.stones.len() + 8);
    let mut bad = bytes.clone();
    bad[16 + header + 20] ^= 1;
    assert!(matches!(from_bytes(&bad), Err(PavementError::Format(m)) if m.contains("checksum")));
    let mut v2 = bytes.clone();
    v2[8] = 2;
    let n = v2.len();
    let h = {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in &v2[..n - 8] {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h
    };
    v2[n - 8..].copy_from_slice(&h.to_le_bytes());
    assert!(matches!(from_bytes(&v2), Err(PavementError::Format(m)) if m.contains("version 2")));
    assert!(from_bytes(b"not a specimen at all, not at all").is_err());
    // VTK: one triangle per face of every stone.
    let faces: usize = s
        .stones
        .iter()
        .map(|st| {
            p.geometry.shapes[st.shape as usize]
                .polyhedron
                .faces()
                .len()
        })
        .sum();
    let vtu = polyhedra_vtu(s, &p.geometry);
    assert!(vtu.contains(&format!("NumberOfCells=\"{faces}\"")));
    let json = pavement_gen::io::to_json(s).unwrap();
    let from_json: pavement_gen::Specimen = serde_json::from_str(&json).unwrap();
    assert_eq!(&from_json, s);
}

#[test]
fn eq1_fit_recovers_a_known_line_from_a_synthetic_series() {
    // n = 0.28765 − 0.028706 n̄_c (the exchanged Table 3) with a deterministic
    // ±0.0005 zig-zag: least squares returns the line to within the zig-zag's leverage.
    let (n0, a) = (0.28765, -0.028706);
    let pts: Vec<(f64, f64)> = (0..12)
        .map(|k| {
            let x = 2.0 + 0.2 * k as f64;
            (x, n0 + a * x + if k % 2 == 0 { 5e-4 } else { -5e-4 })
        })
        .collect();
    let f = fit_eq1(&pts).unwrap();
    // The alternating ±e on an even count of equally spaced x shifts the slope by
    // e·Σ(±)(x−x̄)/Σ(x−x̄)² = 6·0.2·e/(Σ(x−x̄)²) = 6·0.2·5e-4/5.72 ≈ 1.05e-4.
    assert!((f.law.a - a).abs() < 1.1e-4, "{}", f.law.a);
    assert!((f.law.n0 - n0).abs() < 3.5e-4, "{}", f.law.n0);
    assert!(f.r_squared > 0.99);
    let exact: Vec<(f64, f64)> = pts.iter().map(|&(x, _)| (x, n0 + a * x)).collect();
    let g = fit_eq1(&exact).unwrap();
    assert!((g.law.a - a).abs() < 1e-12 && (g.law.n0 - n0).abs() < 1e-12);
}

#[test]
fn compression_lowers_air_voids_and_fits_eq1() {
    let p = small(StoneModel::Spheres);
    let c = calibrate(&p.specimen, &p.geometry, &CalibrationOptions::default()).unwrap();
    println!(
        "{:?}\nfit n0 {:.4} A {:.5} R² {:.3} ; {}",
        c.points,
        c.fit.law.n0,
        c.fit.law.a,
        c.fit.r_squared,
        c.law_json()
    );
    // The lid moves down: the air voids fall at every record, by 4 % strain of (1 − n).
    for w in c.points.windows(2) {
        assert!(w[1].1 < w[0].1);
    }
    let first = c.points[0].1;
    let last = c.points.last().unwrap().1;
    assert!(first - last > 0.02 && first - last < 0.04);
    let law: mortar_model::AirVoidLaw = serde_json::from_str(&c.law_json()).unwrap();
    assert_eq!(law, c.fit.law);
}

/// What the reader refuses beyond the framing, each with the stone and value named:
/// a class the mix does not have, an orientation that is not a rotation, a box side
/// that is not positive, a clump fidelity beyond `MAX_PEBBLES` (which would make the
/// run fit thousands of pebbles per shape), a non-finite size. The files are written
/// by `to_bytes` with a valid checksum, so only these checks can refuse them.
#[test]
fn a_specimen_file_with_values_no_packing_makes_is_refused_by_name() {
    use dem_core::na::{Quaternion, UnitQuaternion};
    use pavement_gen::Specimen;
    let s = small(StoneModel::Spheres).specimen;
    let classes = s
        .mix
        .gradation
        .stone_classes(s.mix.cut_size_mm)
        .unwrap()
        .len();
    type Edit = Box<dyn Fn(&mut Specimen)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "stone 1: class",
            Box::new(move |s| s.stones[1].class = classes as u32),
        ),
        (
            "stone 2: orientation quaternion of norm 2",
            Box::new(|s| {
                s.orientation[2] =
                    UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0))
            }),
        ),
        ("box_size: 0 m", Box::new(|s| s.box_size[1] = 0.0)),
        (
            "65 pebbles",
            Box::new(|s| s.model = StoneModel::Clumps { pebbles: 65 }),
        ),
        (
            "stone 0: size = NaN",
            Box::new(|s| s.stones[0].size = f64::NAN),
        ),
        (
            "stone 3: volume = -1",
            Box::new(|s| s.stones[3].volume = -1.0),
        ),
    ];
    for (expected, edit) in &cases {
        let mut bad = s.clone();
        edit(&mut bad);
        match from_bytes(&to_bytes(&bad).unwrap()) {
            Err(PavementError::Format(m)) => assert!(m.contains(expected), "{expected}: {m}"),
            other => panic!("{expected}: {other:?}"),
        }
    }
    // the unedited specimen still reads
    assert_eq!(from_bytes(&to_bytes(&s).unwrap()).unwrap(), s);
}
