//! The blocks of a VTU's appended data compressed with zlib, as VTK's
//! `vtkZLibDataCompressor` writes them (and ParaView and meshio read them): each array is a
//! header of `UInt64` words, `[blocks, block size, size of a partial last block (0: none),
//! compressed size of each block]`, followed by the zlib streams of its blocks. An array is one
//! block here (its whole byte length), none where it is empty. A block is measured first
//! ([`measure`], for the offsets of the file's header) and compressed again as it is written
//! ([`write()`]), so that neither the raw array nor its stream is held whole.
//!
//! Lossless: the arrays read back to the bit. A particle snapshot of the 1D canonical case
//! shrinks to a fourth (the damage, body and cell arrays to almost nothing, the stress tensor of
//! a 1D run, mostly zeros, to an eighth). zlib's fastest level: its default level made the
//! snapshots of the 1D case 8 % smaller (11 against 12 MB for 62) and the whole run 17 % slower
//! (16.3 against 14.0 s), the fastest costs nothing measurable (wall 0.997 of the uncompressed
//! run's, four alternated pairs).

use flate2::{Compress, Compression, FlushCompress};
use std::io::{self, Write};

/// The attribute of the `<VTKFile>` tag that names the compression.
pub const COMPRESSOR: &str = "vtkZLibDataCompressor";

/// The sizes of one array's block: its raw bytes and their zlib stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    raw: u64,
    data: u64,
}

impl Block {
    /// The bytes the block takes in the file, its header included.
    pub fn len(&self) -> usize {
        self.header().len() * 8 + self.data as usize
    }

    /// Whether the array is empty (the block is its header alone).
    pub fn is_empty(&self) -> bool {
        self.raw == 0
    }

    /// The header's words.
    fn header(&self) -> Vec<u64> {
        if self.raw == 0 {
            vec![0, 0, 0]
        } else {
            vec![1, self.raw, 0, self.data]
        }
    }
}

/// The buffer between an array's values and the compressor (any size gives the same stream,
/// [`Deflater`]).
const PIECE: usize = 1 << 16;

/// The compressor's output buffer: that of `flate2::write::ZlibEncoder`, whose stream this one
/// reproduces to the byte (the stream depends on where the output buffer fills).
const OUT_BUFFER: usize = 32 * 1024;

/// A zlib stream written into `sink` as `flate2::write::ZlibEncoder` writes it when it is given
/// the whole array in one `write_all`: each compression call starts on an emptied output
/// buffer of [`OUT_BUFFER`] bytes and runs until that buffer is full or the input ends, and
/// input that arrives in pieces continues the same buffer. So the stream does not depend on
/// how the array is cut into pieces (the compressor stops at the end of a piece as it would
/// wait for more input), and is the one the whole array gives.
struct Deflater<W: Write> {
    z: Compress,
    out: Vec<u8>,
    sink: W,
    /// The bytes of the stream written so far.
    written: u64,
}

impl<W: Write> Deflater<W> {
    fn new(sink: W) -> Self {
        Self {
            z: Compress::new(Compression::fast(), true),
            out: Vec::with_capacity(OUT_BUFFER),
            sink,
            written: 0,
        }
    }

    /// Writes out what the output buffer holds and empties it.
    fn dump(&mut self) -> io::Result<()> {
        self.sink.write_all(&self.out)?;
        self.written += self.out.len() as u64;
        self.out.clear();
        Ok(())
    }

    /// Ends the stream; returns its length in bytes.
    fn finish(mut self) -> io::Result<u64> {
        loop {
            self.dump()?;
            let before = self.z.total_out();
            self.z
                .compress_vec(&[], &mut self.out, FlushCompress::Finish)
                .map_err(io::Error::other)?;
            if before == self.z.total_out() {
                return Ok(self.written);
            }
        }
    }
}

impl<W: Write> Write for Deflater<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut rest = buf;
        while !rest.is_empty() {
            if self.out.len() == self.out.capacity() {
                self.dump()?;
            }
            let before = self.z.total_in();
            self.z
                .compress_vec(rest, &mut self.out, FlushCompress::None)
                .map_err(io::Error::other)?;
            let taken = (self.z.total_in() - before) as usize;
            if taken == 0 && self.out.len() < self.out.capacity() {
                // As the encoder does on a call that takes nothing: empty the buffer, again.
                self.dump()?;
            }
            rest = &rest[taken..];
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// A writer that counts the bytes it passes on.
struct Counted<W> {
    inner: W,
    bytes: u64,
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Compresses the bytes `write_raw` writes into `sink`; returns how many it wrote and how many
/// their stream took.
fn compress_into<W: Write>(
    sink: W,
    write_raw: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<(u64, u64)> {
    let mut raw = Counted {
        inner: io::BufWriter::with_capacity(PIECE, Deflater::new(sink)),
        bytes: 0,
    };
    write_raw(&mut raw)?;
    let z = raw.inner.into_inner().map_err(|e| e.into_error())?;
    Ok((raw.bytes, z.finish()?))
}

/// The block of the `raw_len` bytes that `write_raw` writes, measured without keeping it.
pub fn measure(
    raw_len: usize,
    write_raw: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<Block> {
    if raw_len == 0 {
        return Ok(Block { raw: 0, data: 0 });
    }
    let (raw, data) = compress_into(io::sink(), write_raw)?;
    Ok(Block { raw, data })
}

/// Writes the block that [`measure`] measured, header and stream, compressing the bytes of
/// `write_raw` again; an error if they do not give the measured block.
pub fn write(
    out: &mut dyn Write,
    block: &Block,
    write_raw: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    for word in block.header() {
        out.write_all(&word.to_le_bytes())?;
    }
    if block.is_empty() {
        return Ok(());
    }
    let (raw, data) = compress_into(&mut *out, write_raw)?;
    if (raw, data) != (block.raw, block.data) {
        return Err(io::Error::other(format!(
            "an array compressed to {data} bytes from {raw}, where it had measured {} from {}",
            block.data, block.raw
        )));
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The block of an array is the one `flate2::write::ZlibEncoder` gives for the whole array
    /// in one write, to the byte, whatever pieces the values come in: on 1.5 MB of values that
    /// fill the compressor's output buffer many times (a smooth field, a noisy one).
    #[test]
    fn the_stream_of_the_whole_array_in_any_pieces() {
        let values: Vec<f64> = (0..200_000)
            .map(|k| {
                let x = k as f64;
                (x * 1e-3).sin()
                    + if k % 7 == 0 {
                        (x * 12.9898).sin() * 43758.5
                    } else {
                        0.0
                    }
            })
            .collect();
        let raw: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), Compression::fast());
        z.write_all(&raw).unwrap();
        let whole = z.finish().unwrap();
        for piece in [8, 1000, 4096, 70_000, raw.len()] {
            let block = measure(raw.len(), |w| {
                raw.chunks(piece).try_for_each(|c| w.write_all(c))
            })
            .unwrap();
            let mut out = Vec::new();
            write(&mut out, &block, |w| {
                raw.chunks(piece).try_for_each(|c| w.write_all(c))
            })
            .unwrap();
            assert_eq!(&out[32..], &whole[..], "pieces of {piece} bytes");
            assert_eq!(out.len(), block.len());
            assert_eq!(read_block(&out).0, raw);
        }
    }
}
