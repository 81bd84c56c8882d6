//! Shared by the fuzz targets: the fuzzer's bytes as f64 values (any bit pattern: NaN, ±∞,
//! subnormals, huge and tiny numbers).

/// The bytes as little-endian f64 values, 8 bytes each (a short tail is dropped).
pub fn floats(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|chunk| {
            let mut bytes = [0u8; 8];
            bytes.copy_from_slice(chunk);
            f64::from_le_bytes(bytes)
        })
        .collect()
}
