#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod air_voids;
mod decay;
mod error;
pub mod friction;
pub mod law;
pub mod modulus;
pub mod paper;
pub mod radius;
pub mod strength;

pub use air_voids::{AirVoidFit, AirVoidLaw};
pub use error::{MortarError, Result};
pub use friction::{CohesionLaw, CoordinationFactor, HopkinsFriction, TemperatureRange};
pub use law::{MortarLaw, MortarState};
pub use modulus::ModulusLaw;
pub use paper::{PaperLaw, PaperLawParams};
pub use radius::{BondGeometry, BondLengthLaw, Enlargement};
pub use strength::{CriticalStrainLaw, StrengthLimit, TensileStrengthLaw};
