#![doc = include_str!("../README.md")]
// The KaTeX loader of the workspace's crate guides (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]

pub mod cli;
