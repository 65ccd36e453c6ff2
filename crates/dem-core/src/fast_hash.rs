//! The hash of the engine's internal maps: the occupied cells of a hashed search grid
//! ([`crate::search`]) and the shared contact constants of a rebuilt contact list
//! ([`crate::contact`]), both rebuilt with every neighbour list.
//!
//! The standard library's SipHash defends a map against keys chosen by an adversary;
//! these keys are cell coordinates and bit patterns of constants the engine computes,
//! and SipHash cost a fifth of the run time of a polydisperse clump packing (sampled
//! with `perf`). [`FastHasher`] folds each 8-byte word into its state with a rotate,
//! xor and multiply by the 64-bit golden ratio (Fibonacci hashing, Knuth, TAOCP
//! vol. 3, §6.4) and finishes with the `fmix64` avalanche of MurmurHash3 (Appleby), so
//! that every key bit reaches the low bits a hash table indexes by.
//!
//! Only lookups and insertions use these maps, never their iteration order, so the
//! hasher changes no result, bit for bit.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A fast, non-cryptographic, deterministic hasher (module docs).
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct FastHasher(u64);

/// A hash map with [`FastHasher`].
pub(crate) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// 2⁶⁴/φ, odd: the multiplier of Fibonacci hashing.
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

impl FastHasher {
    #[inline]
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(GOLDEN);
    }
}

impl Hasher for FastHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            let mut a = [0u8; 8];
            a.copy_from_slice(w);
            self.add(u64::from_le_bytes(a));
        }
        let rest = words.remainder();
        if !rest.is_empty() {
            let mut a = [0u8; 8];
            a[..rest.len()].copy_from_slice(rest);
            // The length tags the tail, so "ab" and "ab\0" differ.
            self.add(u64::from_le_bytes(a) ^ ((rest.len() as u64) << 56));
        }
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.add(x);
    }
    #[inline]
    fn write_u32(&mut self, x: u32) {
        self.add(x as u64);
    }
    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.add(x as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        // fmix64 (MurmurHash3).
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::{BuildHasher, Hash};

    fn hash<T: Hash>(t: &T) -> u64 {
        BuildHasherDefault::<FastHasher>::default().hash_one(t)
    }

    #[test]
    fn cell_keys_spread_over_the_low_bits() {
        // Keys of a hashed grid (x | y << 21 | z << 42) over a 64³ block: the low 12
        // bits a 4,096-bucket table indexes by must be used evenly. With 262,144 keys
        // in 4,096 buckets, 64 per bucket on average; a hash that ignored y and z (or
        // the high bits of the product, as a bare multiply does) would put them in 64
        // buckets only. Allow the largest bucket 2x the mean (a Poisson(64) count
        // exceeds 128 with probability ~1e-10 per bucket).
        let mut buckets = vec![0u32; 4096];
        for z in 0..64u64 {
            for y in 0..64u64 {
                for x in 0..64u64 {
                    let key = (z << 42) | (y << 21) | x;
                    buckets[(hash(&key) & 4095) as usize] += 1;
                }
            }
        }
        let max = *buckets.iter().max().unwrap();
        let empty = buckets.iter().filter(|&&b| b == 0).count();
        assert!(max <= 128, "largest bucket {max}");
        assert_eq!(empty, 0);
    }

    #[test]
    fn equal_keys_equal_hashes_and_tails_differ() {
        let a = [1u64, 2, 3, 4, 5, 6, 7, 8];
        assert_eq!(hash(&a), hash(&[1u64, 2, 3, 4, 5, 6, 7, 8]));
        assert_ne!(hash(&a), hash(&[1u64, 2, 3, 4, 5, 6, 7, 9]));
        let mut h1 = FastHasher::default();
        h1.write(b"ab");
        let mut h2 = FastHasher::default();
        h2.write(b"ab\0");
        assert_ne!(h1.finish(), h2.finish());
    }
}
