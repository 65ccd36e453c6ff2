//! Integration tests of pavement-gen, one module per stage.

mod mix;
mod output;
mod pack;
mod periodic;
mod shape;
