//! Streaming a mission in blocks of records (`sans run`), the fast path first and the plain reader
//! where it stops.

use super::*;

/// A mission's records as [`stream_mission`] hands them over: blocks in file order; an error
/// ends them.
pub type RecordBlocks<'a> =
    &'a mut dyn Iterator<Item = Result<Recycled<MissionRecord>, MissionError>>;

/// How much of a file [`stream_mission`] parses at a time (several hundred records): less than
/// [`PARALLEL_BYTES`], so each chunk is parsed by the thread that asked for it (the run's),
/// and the chunk and the few blocks in use stay in memory already touched.
pub(super) const STREAM_CHUNK_BYTES: usize = 128 << 10;

/// Records a block at a time where the streaming reader takes over (and the room a new block
/// has: most of a chunk of typical lines, about 200 bytes each).
pub(super) const STREAM_BLOCK_RECORDS: usize = 1024;

/// Reads the mission at `path` as `consume` uses its records, a block at a time
/// ([`RecordBlocks`]), so that memory stays a few blocks however long the mission: each block
/// is parsed on `consume`'s own thread as it asks for it ([`Streamed`]) — the fast path's
/// parse of a chunk at a time, and from its first doubt on the streaming reader, which goes
/// past the records already handed over and names any error exactly as [`read_mission`] does.
/// The blocks are [`read_mission`]'s records, in order
/// (`tests::a_streamed_mission_is_the_read_mission`). If `consume` returns early, the reading
/// stops.
pub fn stream_mission<T>(
    path: &Path,
    consume: impl FnOnce(RecordBlocks) -> T,
) -> Result<T, MissionError> {
    stream_mission_in(path, STREAM_CHUNK_BYTES, consume)
}

/// [`stream_mission`] parsing `chunk_bytes` of the file at a time: the fuzz check
/// (`robustness::stream`) puts a short input's lines into many chunks with a small one.
pub fn stream_mission_in<T>(
    path: &Path,
    chunk_bytes: usize,
    consume: impl FnOnce(RecordBlocks) -> T,
) -> Result<T, MissionError> {
    let format = Format::from_path(path)?;
    let stage = fast_stage(path, format, chunk_bytes).unwrap_or_else(|| streaming_stage(path, 0));
    let mut blocks = Streamed { path, recycler: Recycler::new(STREAM_BLOCK_RECORDS, 4), stage };
    Ok(consume(&mut blocks))
}

/// The blocks of [`stream_mission`], each read when it is asked for, on the thread that uses
/// them (a thread of its own for the reading, as up to the twelfth stop, gave the same wall
/// time and cost the LISP run more CPU — docs/performance.md).
pub(super) struct Streamed<'p> {
    path: &'p Path,
    /// The blocks the run holds, the one being filled and a few given back.
    recycler: Recycler<MissionRecord>,
    stage: Stage,
}

/// Where [`Streamed`] is.
pub(super) enum Stage {
    Fast {
        chunks: Chunks<std::fs::File>,
        /// What [`parse_chunk`] may use.
        threads: usize,
        previous: Option<MissionRecord>,
        handed: usize,
    },
    Streaming {
        reader: std::iter::Enumerate<MissionReader<BufReader<std::fs::File>>>,
        handed: usize,
        error: Option<MissionError>,
    },
    /// The file did not open for the streaming reader: its error, once.
    Unopened(Option<MissionError>),
    Done,
}

impl Iterator for Streamed<'_> {
    type Item = Result<Recycled<MissionRecord>, MissionError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let block = match &mut self.stage {
                Stage::Fast { chunks, threads, previous, handed } => match next_fast_block(
                    chunks,
                    *threads,
                    (previous, handed),
                    self.recycler.empty(),
                ) {
                    Ok(Some(block)) => Ok(block),
                    Ok(None) => {
                        self.stage = Stage::Done;
                        return None;
                    }
                    Err(handed) => {
                        self.stage = streaming_stage(self.path, handed);
                        continue;
                    }
                },
                Stage::Streaming { reader, handed, error } => {
                    next_streamed_block(reader, *handed, error, self.recycler.empty())?
                }
                Stage::Unopened(error) => {
                    let error = error.take();
                    self.stage = Stage::Done;
                    Err(error?)
                }
                Stage::Done => return None,
            };
            return Some(block.map(|block| self.recycler.send(block)));
        }
    }
}

/// The fast path's start: `None` (the streaming reader from the first record on) where `path`
/// is no regular file — looked at before it is opened: opening a FIFO takes its writer's data,
/// which the streaming reader's own opening would then wait for in vain — or does not open.
pub(super) fn fast_stage(path: &Path, format: Format, chunk_bytes: usize) -> Option<Stage> {
    std::fs::metadata(path).ok().filter(std::fs::Metadata::is_file)?;
    let file = std::fs::File::open(path).ok()?;
    // Chunks smaller than PARALLEL_BYTES are parsed on one thread whatever the machine has,
    // and asking what it has reads the cgroup's files (≈ 0.2 ms): only asked where it counts.
    let threads = if chunk_bytes < PARALLEL_BYTES {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    };
    Some(Stage::Fast {
        chunks: Chunks::new(format, file, (chunk_bytes, chunk_bytes)),
        threads,
        previous: None,
        handed: 0,
    })
}

/// The fast path's next block (`block` filled): `Ok(None)` once every record was handed over,
/// `Err` with how many were at its first doubt, or at the end if none were (an empty mission
/// is the streaming reader's to name). A chunk without records gives no block.
pub(super) fn next_fast_block(
    chunks: &mut Chunks<std::fs::File>,
    threads: usize,
    (previous, handed): (&mut Option<MissionRecord>, &mut usize),
    mut block: Vec<MissionRecord>,
) -> Result<Option<Vec<MissionRecord>>, usize> {
    let format = chunks.format;
    loop {
        let text = match chunks.next_chunk() {
            Chunk::Text(text) => text,
            Chunk::End if *handed > 0 => return Ok(None),
            Chunk::End | Chunk::Doubt => return Err(*handed),
        };
        block.clear();
        let usable = parse_chunk(format, text, threads, &mut block).is_some()
            && in_order(previous.as_ref(), &block)
            && *handed + block.len() <= MAX_RECORDS;
        if !usable {
            return Err(*handed);
        }
        if let Some(last) = block.last() {
            (*previous, *handed) = (Some(*last), *handed + block.len());
            return Ok(Some(block));
        }
    }
}

/// Whether `records` go on in time from `previous`, each later than the one before, in `f64`
/// and as the single floats the LISP port reads (else the line-by-line reader names the
/// record that does not).
pub(super) fn in_order(previous: Option<&MissionRecord>, records: &[MissionRecord]) -> bool {
    let later = |a: &MissionRecord, b: &MissionRecord| {
        b.time() > a.time() && b.single[field::TIME] > a.single[field::TIME]
    };
    previous.zip(records.first()).is_none_or(|(a, b)| later(a, b))
        && records.windows(2).all(|w| later(&w[0], &w[1]))
}

/// The streaming reader over the whole file, from the record after `handed` on.
pub(super) fn streaming_stage(path: &Path, handed: usize) -> Stage {
    match MissionReader::open(path) {
        Ok(reader) => Stage::Streaming { reader: reader.enumerate(), handed, error: None },
        Err(error) => Stage::Unopened(Some(error)),
    }
}

/// The streaming reader's next block (`block` filled with the records it reads past
/// `handed`); at its error, the records before it first, then the error; `None` at the end.
pub(super) fn next_streamed_block(
    reader: &mut impl Iterator<Item = (usize, Result<MissionRecord, MissionError>)>,
    handed: usize,
    error: &mut Option<MissionError>,
    mut block: Vec<MissionRecord>,
) -> Option<Result<Vec<MissionRecord>, MissionError>> {
    block.clear();
    while block.len() < STREAM_BLOCK_RECORDS && error.is_none() {
        match reader.next() {
            Some((index, Ok(_))) if index < handed => {}
            Some((_, Ok(record))) => block.push(record),
            Some((_, Err(e))) => *error = Some(e),
            None => break,
        }
    }
    if block.is_empty() {
        return error.take().map(Err);
    }
    Some(Ok(block))
}
