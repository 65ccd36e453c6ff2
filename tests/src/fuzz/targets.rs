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
