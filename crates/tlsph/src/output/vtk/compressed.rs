//! The blocks of a VTU's appended data compressed with zlib, as VTK's
//! `vtkZLibDataCompressor` writes them (and ParaView and meshio read them): each array is a
//! header of `UInt64` words, `[blocks, block size, size of a partial last block (0: none),
//! compressed size of each block]`, followed by the zlib streams of its blocks. An array is one
//! block here (its whole byte length), none where it is empty.
//!
//! Lossless: the arrays read back to the bit. A particle snapshot of the 1D canonical case
//! shrinks to a fourth (the damage, body and cell arrays to almost nothing, the stress tensor of
//! a 1D run, mostly zeros, to an eighth). zlib's fastest level: its default level made the
//! snapshots of the 1D case 8 % smaller (11 against 12 MB for 62) and the whole run 17 % slower
//! (16.3 against 14.0 s), the fastest costs nothing measurable (wall 0.997 of the uncompressed
//! run's, four alternated pairs).

use flate2::write::ZlibEncoder;
use flate2::Compression;
use std::io::{self, Write};

/// The attribute of the `<VTKFile>` tag that names the compression.
pub const COMPRESSOR: &str = "vtkZLibDataCompressor";

/// `raw` as one compressed block with its header.
pub fn block(raw: &[u8]) -> io::Result<Vec<u8>> {
    if raw.is_empty() {
        return Ok([0u64, 0, 0].iter().flat_map(|w| w.to_le_bytes()).collect());
    }
    let mut z = ZlibEncoder::new(Vec::with_capacity(raw.len() / 4), Compression::fast());
    z.write_all(raw)?;
    let data = z.finish()?;
    let header = [1u64, raw.len() as u64, 0, data.len() as u64];
    let mut out: Vec<u8> = header.iter().flat_map(|w| w.to_le_bytes()).collect();
    out.extend(data);
    Ok(out)
}

/// The raw bytes of the compressed array at the start of `data` and the bytes it takes
/// (header and blocks): the reader of [`block`], for the tests.
#[cfg(test)]
pub fn read_block(data: &[u8]) -> (Vec<u8>, usize) {
    use std::io::Read;
    let word = |k: usize| u64::from_le_bytes(data[8 * k..8 * k + 8].try_into().unwrap()) as usize;
    let blocks = word(0);
    let sizes: Vec<usize> = (0..blocks).map(|b| word(3 + b)).collect();
    let mut at = 8 * (3 + blocks);
    let mut raw = Vec::new();
    for size in sizes {
        flate2::read::ZlibDecoder::new(&data[at..at + size])
            .read_to_end(&mut raw)
            .unwrap();
        at += size;
    }
    (raw, at)
}
