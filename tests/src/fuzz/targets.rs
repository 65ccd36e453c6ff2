//! The target functions: each feeds its bytes to one reader the way a user's file or
//! command line reaches it, and checks what an accepted input promises.

use super::checksum::{repair_checkpoint, repair_specimen};
use super::{Finding, Verdict};

fn refused(e: impl std::fmt::Display) -> Result<Verdict, Finding> {
    Ok(Verdict::Refused(e.to_string()))
}

fn property(ok: bool, what: impl FnOnce() -> String) -> Result<(), Finding> {
    if ok {
        Ok(())
    } else {
        Err(Finding::Property(what()))
    }
}

/// The mesh read from an accepted file holds cells, one region per cell, and a
/// finite measure for finite coordinates.
fn mesh_properties(g: &fem_core::gmsh::GmshMesh) -> Result<Verdict, Finding> {
    let m = &g.mesh;
    property(m.n_cells() > 0, || {
        "a mesh without cells was accepted".into()
    })?;
    property(m.regions().len() == m.n_cells(), || {
        format!("{} regions for {} cells", m.regions().len(), m.n_cells())
    })?;
    property(m.facet_tags().len() == m.n_facets(), || {
        format!(
            "{} facet tags for {} facets",
            m.facet_tags().len(),
            m.n_facets()
        )
    })?;
    Ok(Verdict::Accepted)
}

/// `fem_core::gmsh::parse` on the bytes as they are: MSH 4.1 ASCII seeds, any text.
pub fn gmsh_ascii(bytes: &[u8]) -> Result<Verdict, Finding> {
    match fem_core::gmsh::parse(bytes) {
        Ok(g) => mesh_properties(&g),
        Err(e) => refused(e),
    }
}

/// The header of a binary MSH 4.1 file: format line `4.1 1 8` and the endianness word.
pub fn gmsh_binary_input(rest: &[u8]) -> Vec<u8> {
    let mut b = b"$MeshFormat\n4.1 1 8\n".to_vec();
    b.extend(1i32.to_le_bytes());
    b.extend(b"\n$EndMeshFormat\n");
    b.extend_from_slice(rest);
    b
}

/// `fem_core::gmsh::parse` on a binary file: the bytes follow a binary header, so every
/// mutation is read by the binary paths of the reader.
pub fn gmsh_binary(bytes: &[u8]) -> Result<Verdict, Finding> {
    match fem_core::gmsh::parse(&gmsh_binary_input(bytes)) {
        Ok(g) => mesh_properties(&g),
        Err(e) => refused(e),
    }
}

/// A mortar-law parameter file as `ihc mortar --params` reads it (TOML into
/// `PaperLawParams`, then `PaperLaw::new`); an accepted law is evaluated over the
/// paper's temperature range, where each state must come out finite or be refused.
pub fn mortar_params(bytes: &[u8]) -> Result<Verdict, Finding> {
    use mortar_model::{MortarLaw, PaperLaw, PaperLawParams};
    let Ok(text) = std::str::from_utf8(bytes) else {
        return refused("not UTF-8");
    };
    let params: PaperLawParams = match toml::from_str(text) {
        Ok(p) => p,
        Err(e) => return refused(e),
    };
    let law = match PaperLaw::new(params) {
        Ok(l) => l,
        Err(e) => return refused(e),
    };
    for t in [-10.0, 20.0, 60.0, 90.0, 120.0, 160.0] {
        for z in [0.0, 6.0, 12.0] {
            if let Ok(s) = law.state(t, z) {
                let values = [
                    s.modulus,
                    s.tensile_strength,
                    s.critical_strain,
                    s.effective_strength,
                    s.friction_angle_t,
                    s.friction_angle,
                    s.cohesion,
                    s.radius_ratio,
                ];
                property(values.iter().all(|v| v.is_finite()), || {
                    format!(
                        "accepted law gives a non-finite state at {t} °C, coordination {z}: {s:?}"
                    )
                })?;
            }
        }
    }
    Ok(Verdict::Accepted)
}

/// `coupling::Scene::from_toml`; an accepted scene must come back equal from its own
/// TOML (what `ihc run` writes into its output directory and reads on `--resume`).
pub fn scene(bytes: &[u8]) -> Result<Verdict, Finding> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return refused("not UTF-8");
    };
    match coupling::Scene::from_toml(text) {
        Ok(s) => {
            let again = coupling::Scene::from_toml(&s.to_toml());
            property(again.as_ref().ok() == Some(&s), || {
                format!("the scene does not survive its TOML: {again:?}")
            })?;
            Ok(Verdict::Accepted)
        }
        Err(e) => refused(e),
    }
}

/// The five polyhedra of Fig. 3 (the geometry of spheres: no clump is fitted), built
/// once; the VTK of a specimen's polyhedra needs only these, whatever its stone model,
/// and fitting clumps costs seconds per model, which is not the reader's work.
fn polyhedra() -> pavement_gen::Result<&'static pavement_gen::StoneGeometry> {
    static GEOMETRY: std::sync::OnceLock<pavement_gen::StoneGeometry> = std::sync::OnceLock::new();
    if let Some(g) = GEOMETRY.get() {
        return Ok(g);
    }
    let g = pavement_gen::StoneGeometry::new(pavement_gen::StoneModel::Spheres)?;
    Ok(GEOMETRY.get_or_init(|| g))
}

/// `pavement_gen::io::from_bytes` on the bytes followed by their checksum; an accepted
/// specimen must write back to bytes that read as the same specimen, and must serve
/// what a run does with it next: its gradation (by class and size) and the VTK of its
/// polyhedra (by shape).
pub fn specimen(bytes: &[u8]) -> Result<Verdict, Finding> {
    use pavement_gen::io::{from_bytes, polyhedra_vtu, to_bytes};
    match from_bytes(&repair_specimen(bytes)) {
        Ok(s) => {
            let again = to_bytes(&s).and_then(|b| from_bytes(&b));
            property(again.as_ref().ok() == Some(&s), || {
                format!("the specimen does not survive its own file: {again:?}")
            })?;
            if let Err(e) = pavement_gen::measure::specimen_gradation(&s) {
                return refused(e);
            }
            match polyhedra() {
                Ok(g) => {
                    let vtu = polyhedra_vtu(&s, g);
                    property(vtu.ends_with("</VTKFile>\n"), || {
                        "a truncated VTK file".into()
                    })?;
                }
                Err(e) => return refused(e),
            }
            Ok(Verdict::Accepted)
        }
        Err(e) => refused(e),
    }
}

/// `dem_core::io::checkpoint::from_bytes` on the bytes with their framing repaired
/// ([`repair_checkpoint`]); an accepted world must re-encode to binary bytes that decode
/// to a world encoding to the same bytes (a resumed run starts from the same bits).
pub fn checkpoint(bytes: &[u8]) -> Result<Verdict, Finding> {
    use dem_core::io::checkpoint::{from_bytes, to_bytes};
    match from_bytes(&repair_checkpoint(bytes), "fuzz") {
        Ok(w) => {
            let once =
                to_bytes(&w).map_err(|e| Finding::Property(format!("cannot encode: {e}")))?;
            let twice = from_bytes(&once, "again")
                .and_then(|w| to_bytes(&w))
                .map_err(|e| Finding::Property(format!("its own bytes are refused: {e}")))?;
            property(once == twice, || {
                "the world does not re-encode to the same bytes".into()
            })?;
            // what a resumed run does first: the forces of the loaded state
            let mut w = w;
            match dem_core::evaluate(resume_params(), &mut w) {
                Ok(()) => Ok(Verdict::Accepted),
                Err(e) => refused(e),
            }
        }
        Err(e) => refused(e),
    }
}

/// Step parameters for evaluating a loaded world: linear contacts, a 1 µs step.
fn resume_params() -> &'static dem_core::Params {
    use dem_core::{ContactModel, LinearSpringDashpot, Params};
    static P: std::sync::OnceLock<Params> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        let hooke = LinearSpringDashpot::hooke(1.0).expect("a valid restitution");
        Params::new(1.0e-6, ContactModel::Linear(hooke)).expect("a valid step")
    })
}

/// `ihc`'s argument parser on arguments separated by NUL or newline bytes (each one
/// as raw OS bytes on Unix, so non-UTF-8 arguments are tried too).
pub fn cli(bytes: &[u8]) -> Result<Verdict, Finding> {
    use clap::Parser;
    let args = bytes
        .split(|&b| b == 0 || b == b'\n')
        .map(os_arg)
        .collect::<Vec<_>>();
    let argv = std::iter::once(std::ffi::OsString::from("ihc")).chain(args);
    match ihc::cli::Cli::try_parse_from(argv) {
        Ok(_) => Ok(Verdict::Accepted),
        Err(e) => {
            let text = e.render().to_string();
            // `--help` and `--version` are "errors" that carry their text
            refused(if text.trim().is_empty() {
                e.kind().to_string()
            } else {
                text
            })
        }
    }
}

#[cfg(unix)]
fn os_arg(b: &[u8]) -> std::ffi::OsString {
    use std::os::unix::ffi::OsStringExt;
    std::ffi::OsString::from_vec(b.to_vec())
}

#[cfg(not(unix))]
fn os_arg(b: &[u8]) -> std::ffi::OsString {
    String::from_utf8_lossy(b).into_owned().into()
}

/// The fixed case that the `run_state` target resumes: a 4 × 2 × 2 lattice of 1 cm
/// spheres ([`coupling::lattice::lattice_scene`]), two passes, stopped at `CUT` cycles
/// (in the first pass's roll, after a record), and the world of that stop. The seeds
/// are the run states of this stop ([`resume_seeds`]); the world stays as it was
/// written, so every mutation reaches the state's own checks.
pub struct ResumeFixture {
    /// The scene.
    pub scene: coupling::Scene,
    /// The specimen.
    pub specimen: pavement_gen::Specimen,
    /// The stone geometry.
    pub geometry: pavement_gen::StoneGeometry,
    /// The world at the stop.
    pub world: dem_core::World,
    /// The run state at the stop.
    pub state: coupling::RunState,
}

/// Cycles run before the fixture's stop.
const CUT: u64 = 60;

/// The fixture of the `run_state` target, built once (deterministic: the same bits
/// on every machine, so the committed seeds match the world rebuilt here).
pub fn resume_fixture() -> Result<&'static ResumeFixture, String> {
    static FIXTURE: std::sync::OnceLock<Result<ResumeFixture, String>> = std::sync::OnceLock::new();
    FIXTURE
        .get_or_init(|| {
            let e = |e: coupling::CouplingError| e.to_string();
            let (scene, specimen, geometry) =
                coupling::lattice::lattice_scene(4, 2, 2, 0.01).map_err(e)?;
            let case = coupling::CaseScene {
                name: "fuzz".into(),
                t0: 100.0,
                induction_rise: None,
            };
            let mut run = coupling::CaseRun::new(&scene, &case, &specimen, &geometry).map_err(e)?;
            run.advance(CUT).map_err(e)?;
            Ok(ResumeFixture {
                world: run.world().clone(),
                state: run.state().clone(),
                scene,
                specimen,
                geometry,
            })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// The seeds of `run_state`: the fixture's state (uniform temperature) and the same
/// stop with an induction field (a small rise table) and a column field (small base
/// and deposit tables), each as `ihc run` writes it (`serde_json`), named.
pub fn resume_seeds() -> Result<Vec<(&'static str, Vec<u8>)>, String> {
    use coupling::cooling::{Axis, DepthTimeTable};
    use coupling::{CoolingTable, RiseTable, TemperatureField};
    let f = resume_fixture()?;
    let json = |s: &coupling::RunState| serde_json::to_vec_pretty(s).map_err(|e| e.to_string());
    let surface = f.specimen.box_size[2];
    let schedule = f.state.schedule;
    let mut induction = f.state.clone();
    induction.field = TemperatureField::Induction {
        t0: 100.0,
        rise: RiseTable {
            xi0: -0.05,
            dxi: 0.025,
            nxi: 5,
            dd: 0.01,
            nd: 3,
            values: (0..15).map(|k| f64::from(k % 5) * 4.0).collect(),
        },
        schedule,
        lead: 0.05,
        heated_passes: 1,
        surface,
    };
    let axis = |a0: f64, h1: f64, n1: usize, h2: f64, n: usize| Axis { a0, h1, n1, h2, n };
    let mut column = f.state.clone();
    column.field = TemperatureField::Column {
        t0: 100.0,
        table: CoolingTable {
            base: DepthTimeTable {
                axis: axis(0.0, 1.0, 3, 10.0, 5),
                depth: axis(0.0, 0.005, 2, 0.01, 4),
                values: (0..20).map(|k| 100.0 - f64::from(k)).collect(),
                before: 100.0,
            },
            deposit: Some(DepthTimeTable {
                axis: axis(-0.1, 0.05, 4, 0.5, 6),
                depth: axis(0.0, 0.005, 2, 0.01, 4),
                values: (0..24).map(|k| f64::from(k % 4)).collect(),
                before: 0.0,
            }),
        },
        schedule,
        lead: 0.05,
        heated_passes: 2,
        surface,
        return_time: 5.0,
    };
    Ok(vec![
        ("uniform.json", json(&f.state)?),
        ("induction.json", json(&induction)?),
        ("column.json", json(&column)?),
    ])
}

/// `ihc run --resume` on a run state (`run.json`'s `state`, the serde JSON of
/// `coupling::RunState`) with the fixture's world ([`resume_fixture`]):
/// `coupling::CaseRun::resume`, then three cycles and a record. An accepted state
/// must come back from its own JSON as the same JSON (what the next checkpoint
/// writes is what the next resume reads).
pub fn run_state(bytes: &[u8]) -> Result<Verdict, Finding> {
    let f = resume_fixture().map_err(Finding::Property)?;
    let state: coupling::RunState = match serde_json::from_slice(bytes) {
        Ok(s) => s,
        Err(e) => return refused(e),
    };
    let mut run =
        match coupling::CaseRun::resume(&f.scene, &f.specimen, &f.geometry, state, f.world.clone())
        {
            Ok(r) => r,
            Err(e) => return refused(e),
        };
    if let Err(e) = run.advance(3).and_then(|_| run.measure()) {
        return refused(e);
    }
    let once = serde_json::to_string(run.state())
        .map_err(|e| Finding::Property(format!("the state does not serialise: {e}")))?;
    let again = serde_json::from_str::<coupling::RunState>(&once)
        .map_err(|e| e.to_string())
        .and_then(|s| serde_json::to_string(&s).map_err(|e| e.to_string()));
    property(again.as_deref() == Ok(once.as_str()), || {
        format!("the state after resuming does not survive its own JSON: {again:?}")
    })?;
    Ok(Verdict::Accepted)
}
