//! A small seeded mutator for the `cargo test` budget: the byte-level moves of
//! libFuzzer's default mutators (flip, replace, insert, erase, duplicate, splice across
//! the corpus) plus tokens that readers of numbers and structure stumble on.

use rand::{Rng, RngExt};

/// Tokens worth inserting: numbers at the edges of their types, non-finite spellings,
/// structure of TOML, JSON and MSH.
const TOKENS: &[&[u8]] = &[
    b"0",
    b"-1",
    b"1e308",
    b"-1e308",
    b"nan",
    b"inf",
    b"-inf",
    b"NaN",
    b"1e-320",
    b"4294967295",
    b"4294967296",
    b"18446744073709551615",
    b"18446744073709551616",
    b"9223372036854775807",
    b"99999999999999999999",
    b"\"",
    b"[",
    b"]",
    b"{",
    b"}",
    b"=",
    b",",
    b"\n",
    b"[[cases]]\n",
    b"$EndNodes\n",
    b"$Elements\n",
    b"$Nodes\n",
    b"$Entities\n",
    b"--",
    b"\0",
    &[0xff; 8],
    &[0; 8],
    &[0, 0, 0, 0, 0, 0, 0xf8, 0x7f],
    &[0, 0, 0, 0, 0, 0, 0xf0, 0x7f],
    &[0xff, 0xff, 0xff, 0x7f],
    &[0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01],
];

/// A mutation of `input`: one to four moves, drawing from `corpus` for splices.
pub fn mutate(input: &[u8], corpus: &[Vec<u8>], rng: &mut impl Rng) -> Vec<u8> {
    let mut out = input.to_vec();
    let moves = rng.random_range(1..=4);
    for _ in 0..moves {
        let n = out.len();
        match rng.random_range(0..8u32) {
            // flip a bit
            0 if n > 0 => {
                let k = rng.random_range(0..n);
                out[k] ^= 1 << rng.random_range(0..8u32);
            }
            // replace a byte
            1 if n > 0 => {
                let k = rng.random_range(0..n);
                out[k] = rng.random();
            }
            // insert a token
            2 => {
                let k = rng.random_range(0..=n);
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                out.splice(k..k, t.iter().copied());
            }
            // replace a run of bytes by a token
            3 if n > 0 => {
                let k = rng.random_range(0..n);
                let len = rng.random_range(1..=(n - k).min(24));
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                out.splice(k..k + len, t.iter().copied());
            }
            // erase a run
            4 if n > 0 => {
                let k = rng.random_range(0..n);
                let len = rng.random_range(1..=(n - k).min(64));
                out.drain(k..k + len);
            }
            // duplicate a run
            5 if n > 0 => {
                let k = rng.random_range(0..n);
                let len = rng.random_range(1..=(n - k).min(256));
                let run: Vec<u8> = out[k..k + len].to_vec();
                let at = rng.random_range(0..=n);
                out.splice(at..at, run);
            }
            // splice a run of another corpus entry
            6 if !corpus.is_empty() => {
                let other = &corpus[rng.random_range(0..corpus.len())];
                if !other.is_empty() {
                    let k = rng.random_range(0..other.len());
                    let len = rng.random_range(1..=(other.len() - k).min(256));
                    let at = rng.random_range(0..=n);
                    out.splice(at..at, other[k..k + len].iter().copied());
                }
            }
            // truncate
            _ if n > 0 => out.truncate(rng.random_range(0..n)),
            _ => out.push(rng.random()),
        }
    }
    out
}
