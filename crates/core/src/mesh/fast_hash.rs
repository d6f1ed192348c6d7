//! A fast, deterministic hasher for the meshes' integer keys (grid cells, vertex indices,
//! edges): the multiply–rotate word hash of rustc's `FxHasher`. The standard SipHash resists
//! crafted keys, which these maps do not need; it was about 5 % of a transfer's time in
//! welding and edge maps.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A `HashMap` with [`FastHasher`].
pub type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// hash ← (hash.rotl(5) ⊕ word) · K per 64-bit word.
#[derive(Clone, Copy, Debug, Default)]
pub struct FastHasher {
    hash: u64,
}

const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FastHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(K);
    }
}

impl Hasher for FastHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for chunk in &mut chunks {
            self.add(u64::from_le_bytes(chunk.try_into().expect("8 bytes")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut word = [0u8; 8];
            word[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(word));
        }
    }

    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }

    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }

    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fast_map_keeps_every_key_apart() {
        let mut map: FastMap<(i64, i64, i64), usize> = FastMap::default();
        let keys: Vec<(i64, i64, i64)> = (-20..20).flat_map(|x| (-20..20).flat_map(move |y| (-5..5).map(move |z| (x, y, z)))).collect();
        for (i, &k) in keys.iter().enumerate() {
            map.insert(k, i);
        }
        assert_eq!(map.len(), keys.len());
        assert!(keys.iter().enumerate().all(|(i, k)| map[k] == i));
        let edges: FastMap<[u32; 2], u32> = (0..1000u32).map(|i| ([i, i + 1], i)).collect();
        assert_eq!(edges.len(), 1000);
        assert_eq!(edges[&[500, 501]], 500);
    }
}
