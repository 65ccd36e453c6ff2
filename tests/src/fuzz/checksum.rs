//! Checksum repair: a fuzzer that flips a byte of a checksummed file mostly tests the
//! checksum. The specimen and checkpoint targets repair checksums and lengths before
//! reading, so that mutations reach the decoder behind them (the checksum test itself
//! is a unit test of each reader).

/// The JSON checkpoint's signature line prefix.
const JSON_SIGNATURE: &[u8] = b"dem-core checkpoint ";

/// The binary checkpoint's magic.
const BINARY_MAGIC: [u8; 8] = [0x89, b'D', b'E', b'M', b'\r', b'\n', 0x1a, b'\n'];

/// FNV-1a 64 (the hash of specimen files and JSON checkpoints).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A specimen file whose content is `body`: the body and its FNV-1a 64 checksum
/// (`pavement_gen::io`, binary form).
pub fn repair_specimen(body: &[u8]) -> Vec<u8> {
    let mut out = body.to_vec();
    out.extend_from_slice(&fnv1a64(body).to_le_bytes());
    out
}

/// `input` with the framing of a checkpoint made consistent with its state:
/// - binary (starts with the magic, at least header + trailer long): the trailer's
///   state length, CRC-32 and end marker rewritten for the bytes between;
/// - JSON (starts with the signature and has three header lines): the length and hash
///   lines rewritten for the JSON after them, the version line kept;
/// - anything else: unchanged.
pub fn repair_checkpoint(input: &[u8]) -> Vec<u8> {
    const HEADER: usize = 20;
    const TRAILER: usize = 16;
    if input.starts_with(&BINARY_MAGIC) && input.len() >= HEADER + TRAILER {
        let mut out = input.to_vec();
        let n = out.len();
        let held = (n - HEADER - TRAILER) as u64;
        out[n - 16..n - 8].copy_from_slice(&held.to_le_bytes());
        let crc = crc32fast::hash(&out[..n - 8]);
        out[n - 8..n - 4].copy_from_slice(&crc.to_le_bytes());
        out[n - 4..].copy_from_slice(&[b'E', b'N', b'D', 0x89]);
        return out;
    }
    if input.starts_with(JSON_SIGNATURE) {
        let mut lines = input.splitn(4, |&b| b == b'\n');
        if let (Some(version), Some(_), Some(_), Some(json)) =
            (lines.next(), lines.next(), lines.next(), lines.next())
        {
            let mut out = version.to_vec();
            out.extend_from_slice(
                format!("\nlength {}\nfnv1a64 {:016x}\n", json.len(), fnv1a64(json)).as_bytes(),
            );
            out.extend_from_slice(json);
            return out;
        }
    }
    input.to_vec()
}
