//! A capture run across MPI ranks (feature `mpi`): `mpirun -n R overturn capture … --mpi`.
//!
//! Every rank sets the run up from the same command line. Rank 0 owns the run: it holds the
//! lock, the durable samples file and the tables, and hands out chunks of sample indices on
//! request, so a rank that drew costly samples (rapier runs vary) simply asks less often. It
//! computes chunks itself too, on a thread of its own. The rows come back as CSV, are put in
//! index order and go through the same path as a run on one machine ([`write_sweep`] with
//! [`Source::Elsewhere`]): the tables are the same bytes for every R, and nothing is reduced
//! across ranks in floating point (the summary is folded on rank 0 from the rows in order).
//!
//! A rank that errs sends its error: the run stops with it, naming the rank, after telling every
//! rank to stop; the rows already written stay in the partial file and `--resume` continues. A
//! rank that dies takes the job down with it (mpirun's default), and the same holds.
//!
//! Protocol (tags): a worker sends REQUEST; rank 0 answers ASSIGN [point, start, end] (start =
//! end: stop); the worker computes and sends ROWS (16 bytes: point and start, little-endian,
//! then the CSV) or FAILED (the error's text), and asks again.

use crate::body::Body;
use crate::ensemble::capture::Ranges;
use crate::ensemble::durable::sweep::{
    write_sweep, Source, SweepFiles, SweepObserver, SweepOptions,
};
use crate::ensemble::{CaptureSample, EnsembleError, EnsembleOptions};
use crate::mass_geometry::MassModel;
use crate::output::Provenance;
use crate::setting::SettingError;
use mpi::collective::Root;
use mpi::point_to_point::{Destination, MatchedReceiveVec, Source as _};
use mpi::topology::{Communicator, SimpleCommunicator};
use std::collections::{BTreeMap, VecDeque};
use std::path::Path;

const TAG_REQUEST: i32 = 1;
const TAG_ASSIGN: i32 = 2;
const TAG_ROWS: i32 = 3;
const TAG_FAILED: i32 = 4;

/// Rank 0's wait between two polls of its queue when nothing arrived (it polls rather than
/// blocks: a blocking receive in Open MPI spins a core).
const POLL: std::time::Duration = std::time::Duration::from_micros(200);

/// The default chunk for `samples` per point over `ranks`: about 16 chunks per rank per point,
/// at most [`crate::ensemble::CHUNK`], at least 1.
pub fn default_chunk(samples: usize, ranks: usize) -> usize {
    (samples / (16 * ranks.max(1))).clamp(1, crate::ensemble::CHUNK)
}

/// Runs the capture run `opts` on `body` across the ranks of `world`, each computing with
/// `threads` threads (none: all cores), in chunks of `chunk` samples. Rank 0 writes the tables
/// into `out` and returns them; the other ranks return none.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep_mpi(
    world: &SimpleCommunicator,
    body: &Body,
    opts: &SweepOptions,
    out: &Path,
    prov: &Provenance,
    observer: &dyn SweepObserver,
    chunk: usize,
    threads: Option<usize>,
) -> Result<Option<SweepFiles>, EnsembleError> {
    // Every rank runs the same thing: the run's identity (crate version, body hash, every
    // setting, the points) hashed and compared with rank 0's before anything is computed.
    let mine = crate::digest::fnv1a64(opts.identity(body).as_bytes());
    let mut root_id = mine;
    world.process_at_rank(0).broadcast_into(&mut root_id);
    if root_id == GAVE_UP {
        return Err(EnsembleError::RankFailed(
            "rank 0 could not set the run up (its error is in its output)".to_owned(),
        ));
    }
    if root_id != mine {
        let why =
            "its run differs from rank 0's (another binary, body file or command line on its node)";
        stop_after_failure(world, why);
        return Err(EnsembleError::RankFailed(format!(
            "rank {}: {why}",
            world.rank()
        )));
    }
    let setup = || -> Result<_, EnsembleError> {
        if chunk == 0 {
            return Err(EnsembleError::from(SettingError::new(
                "mpi_chunk",
                0,
                "must be at least 1",
            )));
        }
        if opts.paired {
            return Err(EnsembleError::Incompatible(
                "paired runs are not run across MPI ranks: run the two ensembles as two runs",
            ));
        }
        let points = opts.resolved_points(body)?;
        let models = models(&points)?;
        Ok((pool(threads)?, points, models))
    };
    let (pool, points, models) = match setup() {
        Ok(x) => x,
        Err(e) => {
            stop_after_failure(world, &e.to_string());
            return Err(e);
        }
    };
    let runners = match runners(&points, &models) {
        Ok(r) => r,
        Err(e) => {
            stop_after_failure(world, &e.to_string());
            return Err(e);
        }
    };
    if world.rank() != 0 {
        work(world, &pool, &runners);
        return Ok(None);
    }
    if world.size() == 1 {
        return pool
            .install(|| crate::ensemble::durable::sweep::run_sweep(body, opts, out, prov, observer))
            .map(Some);
    }
    std::thread::scope(|scope| {
        let (to_local, local_rx) = std::sync::mpsc::channel::<(usize, u64, u64)>();
        let (local_tx, from_local) = std::sync::mpsc::channel::<Reply>();
        let run = &runners;
        let local = scope.spawn(move || {
            pool.install(|| {
                for (p, start, end) in local_rx {
                    let reply = compute(run, p, start..end)
                        .map(|rows| (p, start, rows))
                        .map_err(|e| format!("rank 0: {e}"));
                    if local_tx.send(reply).is_err() {
                        break;
                    }
                }
            })
        });
        let mut co = Coordinator {
            world,
            chunk: chunk as u64,
            idle: Vec::new(),
            local: Some(to_local),
            local_busy: false,
            from_local,
            stopped: 0,
        };
        let mut remote = |p: usize,
                          _: &Body,
                          _: &EnsembleOptions,
                          range: std::ops::Range<u64>,
                          sink: &mut dyn FnMut(&[CaptureSample])|
         -> Result<(), EnsembleError> { co.point(p, range, sink) };
        let result = write_sweep(
            body,
            opts,
            out,
            prov,
            observer,
            Source::Elsewhere(&mut remote),
        );
        co.stop_all();
        let _ = local.join();
        result.map(Some)
    })
}

/// What rank 0 broadcasts instead of the run's identity when it could not set the run up.
const GAVE_UP: u64 = u64::MAX;

/// A rank that cannot take part in the run (its set-up failed before [`run_sweep_mpi`]: a body
/// file unreadable on its node, a bad option, …): it joins the opening broadcast, then says why
/// and waits to be stopped, so that no rank waits for it. On rank 0 it tells every rank not to
/// start.
pub fn give_up(world: &SimpleCommunicator, why: &str) {
    if world.size() == 1 {
        return;
    }
    let mut root_id = GAVE_UP;
    world.process_at_rank(0).broadcast_into(&mut root_id);
    if world.rank() == 0 || root_id == GAVE_UP {
        return;
    }
    stop_after_failure(world, why);
}

/// After the opening broadcast, a failed set-up: rank 0 stops every worker; a worker sends
/// its error and waits to be stopped.
fn stop_after_failure(world: &SimpleCommunicator, why: &str) {
    if world.size() == 1 {
        return;
    }
    if world.rank() == 0 {
        let mut co = Coordinator {
            world,
            chunk: 1,
            idle: Vec::new(),
            local: None,
            local_busy: false,
            from_local: std::sync::mpsc::channel().1,
            stopped: 0,
        };
        co.stop_all();
        return;
    }
    let root = world.process_at_rank(0);
    root.send_with_tag(
        format!("rank {}: {why}", world.rank()).as_bytes(),
        TAG_FAILED,
    );
    loop {
        root.send_with_tag(&[0u8; 0][..], TAG_REQUEST);
        let (job, _) = root.receive_vec_with_tag::<u64>(TAG_ASSIGN);
        if job[1] == job[2] {
            return;
        }
        root.send_with_tag(
            format!("rank {}: {why}", world.rank()).as_bytes(),
            TAG_FAILED,
        );
    }
}

/// A thread pool of `threads` (all cores if none).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, EnsembleError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    b.build().map_err(|e| {
        EnsembleError::from(SettingError::new(
            "threads",
            threads.map_or("default".to_owned(), |t| t.to_string()),
            format!("no thread pool: {e}"),
        ))
    })
}

/// The mass model of every point, built once per rank.
fn models(
    points: &[(
        crate::ensemble::durable::sweep::Point,
        Body,
        EnsembleOptions,
    )],
) -> Result<Vec<MassModel>, EnsembleError> {
    points
        .iter()
        .map(|(_, bk, _)| MassModel::new(bk).map_err(Into::into))
        .collect()
}

/// Every point's set-up, made once per rank: a chunk then costs its samples only.
fn runners<'a>(
    points: &'a [(
        crate::ensemble::durable::sweep::Point,
        Body,
        EnsembleOptions,
    )],
    models: &'a [MassModel],
) -> Result<Vec<Ranges<'a>>, EnsembleError> {
    points
        .iter()
        .zip(models)
        .map(|((_, bk, eo), m)| Ranges::new(bk, m, eo))
        .collect()
}

/// The rows of `range` of point `p`, or the error.
fn compute(
    runners: &[Ranges<'_>],
    p: usize,
    range: std::ops::Range<u64>,
) -> Result<Vec<CaptureSample>, EnsembleError> {
    let mut rows = Vec::with_capacity((range.end - range.start) as usize);
    runners[p].compute(range, &|_| {}, &mut |c| rows.extend_from_slice(c))?;
    Ok(rows)
}

/// A chunk's rows from rank 0's own thread, or its error.
type Reply = Result<(usize, u64, Vec<CaptureSample>), String>;

/// A worker rank: asks for chunks until told to stop.
fn work(world: &SimpleCommunicator, pool: &rayon::ThreadPool, runners: &[Ranges<'_>]) {
    let root = world.process_at_rank(0);
    loop {
        root.send_with_tag(&[0u8; 0][..], TAG_REQUEST);
        let (job, _) = root.receive_vec_with_tag::<u64>(TAG_ASSIGN);
        let (p, start, end) = (job[0] as usize, job[1], job[2]);
        if start == end {
            return;
        }
        match pool
            .install(|| compute(runners, p, start..end))
            .and_then(|rows| encode(p, start, &rows))
        {
            Ok(bytes) => root.send_with_tag(&bytes[..], TAG_ROWS),
            Err(e) => {
                root.send_with_tag(format!("rank {}: {e}", world.rank()).as_bytes(), TAG_FAILED)
            }
        }
    }
}

/// A chunk's message: point and start, then the rows as CSV with its header.
fn encode(p: usize, start: u64, rows: &[CaptureSample]) -> Result<Vec<u8>, EnsembleError> {
    let mut bytes = Vec::with_capacity(16 + 200 * rows.len());
    bytes.extend_from_slice(&(p as u64).to_le_bytes());
    bytes.extend_from_slice(&start.to_le_bytes());
    bytes.extend(crate::ensemble::durable::resume::encode(
        Path::new("(MPI message)"),
        rows,
        true,
    )?);
    Ok(bytes)
}

/// The point, start and rows of a chunk's message.
fn decode(bytes: &[u8]) -> Result<(usize, u64, Vec<CaptureSample>), String> {
    if bytes.len() < 16 {
        return Err(format!("a rows message of {} bytes", bytes.len()));
    }
    let word = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap_or([0; 8]));
    let rows = csv::Reader::from_reader(&bytes[16..])
        .deserialize::<CaptureSample>()
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("a rows message that does not parse: {e}"))?;
    Ok((word(0) as usize, word(8), rows))
}

/// Rank 0's side: the chunks of the current point, the ranks waiting for work.
struct Coordinator<'a> {
    world: &'a SimpleCommunicator,
    chunk: u64,
    /// Worker ranks that asked for work when there was none.
    idle: Vec<i32>,
    /// Rank 0's own thread (none once stopped).
    local: Option<std::sync::mpsc::Sender<(usize, u64, u64)>>,
    local_busy: bool,
    from_local: std::sync::mpsc::Receiver<Reply>,
    /// Worker ranks told to stop.
    stopped: usize,
}

impl Coordinator<'_> {
    /// Tells `rank` to compute `job` ([point, start, end]; start = end: stop).
    fn assign(&self, rank: i32, job: [u64; 3]) {
        self.world
            .process_at_rank(rank)
            .send_with_tag(&job[..], TAG_ASSIGN);
    }

    /// Point `p`'s indices `range`, computed across the ranks, to `sink` in index order.
    fn point(
        &mut self,
        p: usize,
        range: std::ops::Range<u64>,
        sink: &mut dyn FnMut(&[CaptureSample]),
    ) -> Result<(), EnsembleError> {
        let mut queue: VecDeque<(u64, u64)> = (range.start..range.end)
            .step_by(self.chunk as usize)
            .map(|s| (s, s.saturating_add(self.chunk).min(range.end)))
            .collect();
        let mut done: BTreeMap<u64, Vec<CaptureSample>> = BTreeMap::new();
        let mut next = range.start;
        let failed = |why: String| EnsembleError::RankFailed(why);
        while next < range.end {
            let mut busy = false;
            // Hand queued chunks to waiting ranks, and to rank 0's own thread.
            while !queue.is_empty() && !self.idle.is_empty() {
                let (s, e) = queue.pop_front().unwrap_or_default();
                let r = self.idle.pop().unwrap_or(1);
                self.assign(r, [p as u64, s, e]);
                busy = true;
            }
            if !self.local_busy {
                if let (Some(tx), Some((s, e))) = (&self.local, queue.front().copied()) {
                    if tx.send((p, s, e)).is_ok() {
                        queue.pop_front();
                        self.local_busy = true;
                        busy = true;
                    }
                }
            }
            match self.from_local.try_recv() {
                Ok(Ok((q, s, rows))) if q == p => {
                    self.local_busy = false;
                    done.insert(s, rows);
                    busy = true;
                }
                Ok(Ok(_)) => self.local_busy = false,
                Ok(Err(why)) => {
                    self.local_busy = false;
                    return Err(failed(why));
                }
                Err(std::sync::mpsc::TryRecvError::Disconnected) if self.local_busy => {
                    return Err(failed(
                        "rank 0: its computing thread stopped (a panic in the model)".to_owned(),
                    ));
                }
                Err(_) => {}
            }
            if let Some((msg, status)) = self.world.any_process().immediate_matched_probe() {
                busy = true;
                let rank = status.source_rank();
                let tag = status.tag();
                let (bytes, _) = (msg, status).matched_receive_vec::<u8>();
                match tag {
                    TAG_REQUEST => match queue.pop_front() {
                        Some((s, e)) => self.assign(rank, [p as u64, s, e]),
                        None => self.idle.push(rank),
                    },
                    TAG_ROWS => {
                        let (q, s, rows) = decode(&bytes)
                            .map_err(|why| failed(format!("from rank {rank}: {why}")))?;
                        if q == p {
                            done.insert(s, rows);
                        }
                    }
                    _ => return Err(failed(String::from_utf8_lossy(&bytes).into_owned())),
                }
            }
            while let Some(rows) = done.remove(&next) {
                next += rows.len() as u64;
                if rows.is_empty() {
                    return Err(failed(format!("an empty chunk at index {next}")));
                }
                sink(&rows);
            }
            if !busy {
                std::thread::sleep(POLL);
            }
        }
        Ok(())
    }

    /// Tells every worker rank to stop (those computing a chunk when they next ask; their rows
    /// are dropped), and rank 0's own thread.
    fn stop_all(&mut self) {
        self.local = None;
        let workers = (self.world.size() - 1) as usize;
        for r in std::mem::take(&mut self.idle) {
            self.assign(r, [0, 0, 0]);
            self.stopped += 1;
        }
        while self.stopped < workers {
            let (msg, status) = self.world.any_process().matched_probe();
            let (tag, rank) = (status.tag(), status.source_rank());
            let _ = (msg, status).matched_receive_vec::<u8>();
            if tag == TAG_REQUEST {
                self.assign(rank, [0, 0, 0]);
                self.stopped += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_scale_with_the_ranks_within_bounds() {
        assert_eq!(default_chunk(1000, 2), 31);
        assert_eq!(default_chunk(10, 64), 1);
        assert_eq!(default_chunk(10_000_000, 2), crate::ensemble::CHUNK);
    }
}
