//! The one list of verification and benchmark cases (LAMMPS-style: one registration
//! place; a case lives in `src/cases/<crate>.rs`).

use crate::case::Case;
use crate::cases;

/// Every case of the workspace, verification and benchmark, in a stable order.
pub fn cases() -> Vec<Case> {
    let mut all = Vec::new();
    all.extend(cases::mortar::cases());
    all.extend(cases::heat::cases());
    all.extend(cases::sampling::cases());
    all.extend(cases::em::cases());
    all.extend(cases::em3d::cases());
    all.extend(cases::team7::cases());
    all.extend(cases::em2d::cases());
    all.extend(cases::dem::cases());
    all.extend(cases::bond::cases());
    all.extend(cases::bonded_bed::cases());
    all.extend(cases::burgers::cases());
    all.extend(cases::clump::cases());
    all.extend(cases::wall::cases());
    all.extend(cases::periodic::cases());
    all.extend(cases::pack::cases());
    all.extend(cases::coupling::cases());
    all.extend(cases::cooling::cases());
    all
}
