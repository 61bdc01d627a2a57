//! The tests' deterministic randomness.

/// splitmix64: the next value of the sequence whose state is `state`
/// (small, fast, and the same sequence on every machine).
///
/// ```
/// let mut s = 1;
/// let a = fixel_host_tests::rng::splitmix64(&mut s);
/// assert_ne!(a, fixel_host_tests::rng::splitmix64(&mut s));
/// ```
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
