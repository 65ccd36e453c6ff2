//! Integration tests of pavement-gen, one module per stage.

mod mix;
mod pack;
mod shape;
