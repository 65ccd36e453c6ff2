//! The command line of `ihc` as a library: the argument types and their parser, so that
//! the parsing a user's arguments go through can be tested and fuzzed without running
//! a command (the binary `ihc` is `src/main.rs`).
//!
//! ```
//! use clap::Parser;
//! use ihc::cli::{Cli, Command};
//!
//! let cli = Cli::try_parse_from(["ihc", "mortar", "--from", "-10", "--step", "5"]).unwrap();
//! let Command::Mortar(args) = cli.command else { panic!("not `ihc mortar`") };
//! assert_eq!((args.from, args.to, args.step), (-10.0, 160.0, 5.0));
//! // a bad argument is clap's error, never a panic
//! assert!(Cli::try_parse_from(["ihc", "mortar", "--step", "ten"]).is_err());
//! ```

pub mod cli;
