//! The digest of bytes that the body files, the provenance sidecars and the durable samples
//! files share: FNV-1a 64-bit, stable across platforms and free of dependencies.

/// FNV-1a 64-bit of `bytes`: a stable fingerprint (of a body file's text, a table, a row), not
/// a cryptographic hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::fnv1a64;

    /// The published FNV-1a 64 test vectors (the empty string is the offset basis).
    #[test]
    fn matches_the_published_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
