//! Index arithmetic of the tabulated fields ([`crate::RiseTable`],
//! [`crate::cooling::DepthTimeTable`], [`crate::PassSchedule`]), which are sampled at
//! every bond every cycle.

/// `⌊u⌋` as an index, for `u ≥ 0`; 0 for a negative `u` or NaN; `usize::MAX` above its
/// range. This is the float-to-integer cast, which truncates (toward zero) and
/// saturates: for `u ≥ 0` it is the value `u.floor() as usize` gives, and for NaN too.
/// On the baseline x86-64 target (SSE2, no `roundsd`) `f64::floor` is a call into libm;
/// the cast is one instruction.
#[inline]
pub(crate) fn floor_index(u: f64) -> usize {
    u as usize
}

#[cfg(test)]
mod tests {
    use super::floor_index;

    #[test]
    fn the_cast_is_the_floor_on_the_non_negative_reals() {
        // Integers, just below and above them, the subnormal and huge ends, and the
        // values a table lookup meets (fractions of a node spacing).
        let samples = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            0.5,
            1.0 - f64::EPSILON / 2.0,
            1.0,
            1.0 + f64::EPSILON,
            2.999_999_999,
            3.0,
            41.7,
            (1u64 << 52) as f64 + 0.5,
            (1u64 << 53) as f64,
            1.0e300,
            f64::INFINITY,
        ];
        for u in samples {
            assert_eq!(floor_index(u), u.floor() as usize, "u = {u:e}");
        }
        // NaN and negatives: 0, as `u.floor() as usize` gives for NaN and as the
        // callers' clamps at 0 give for negatives.
        assert_eq!(floor_index(f64::NAN), 0);
        assert_eq!(floor_index(f64::NAN), f64::NAN.floor() as usize);
        assert_eq!(floor_index(-0.5), 0);
        assert_eq!(floor_index(-3.0), 0);
    }
}
