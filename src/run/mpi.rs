//! Across machines over MPI (cargo feature `mpi`): under `mpirun` or `srun`, rank 0 is the
//! manager and runs pipov as on one machine, with an executor whose attempts are carried out
//! by the other ranks; each worker rank runs them as the local executor does (a stock POV-Ray
//! process, its output read back and checked) and sends the output back over MPI, images
//! included, so that no output directory need be shared. The pool on the manager keeps its
//! rules (largest first, workers ask for more as they finish, retries, cancels, time-outs,
//! SIGINT), each of its workers being a slot on some rank.
//!
//! Every rank must read the scene and the user's files at the same paths: on one host they are,
//! across hosts the working directory must be on a file system they share (docs/CLUSTER.md).
//! The manager's scratch directory (the scene copies the passes write) need not be: a worker
//! rank that does not see it keeps a copy of its own at the same path, the manager sending each
//! file before the first attempt that may read it ([`ScratchCopies`]).

use std::collections::{BTreeMap, HashMap};
use std::future::Future;
use std::os::unix::fs::DirBuilderExt;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

use mpi::Threading;
use mpi::environment::Universe;
use mpi::point_to_point::{Destination, MatchedReceiveVec, Source};
use mpi::topology::{Communicator, SimpleCommunicator};
use serde::{Deserialize, Serialize};
use tokio::sync::oneshot;

use super::command::Invocation;
use super::deployment::{Deployment, WorkerMachine};
use super::digest::file_sha256;
use super::executor::{Executor, worker_builder};
use super::failure::Failure;
use super::pool::{Attempt, Attempted, Attempter, Place, Pool, PoolConfig, Processes};
pub use super::program::povray_version;
use super::work::{WorkOutput, WorkTask};

const TAG_HELLO: i32 = 1;
const TAG_ATTEMPT: i32 = 2;
const TAG_CANCEL: i32 = 3;
const TAG_RESULT: i32 = 4;
const TAG_IMAGE: i32 = 5;
const TAG_STOP: i32 = 6;
/// How long a cancelled attempt waits for its worker rank's answer (mpirun kills what is left
/// of a job a second after it stops it).
const CANCEL_ANSWER: Duration = Duration::from_millis(250);
const TAG_CHECK: i32 = 7;
const TAG_CHECKED: i32 = 8;
const TAG_FILE: i32 = 9;

/// Whether this process was started by an MPI launcher (`mpirun`, `srun --mpi=pmix`): only
/// then is MPI initialised, so that a plain `pipov` never starts it.
pub fn launched() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// What a worker rank tells the manager when it starts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Hello {
    pub host: String,
    pub cores: usize,
    /// The user's `--jobs`, per worker rank; None: from the rank's cores.
    pub jobs: Option<usize>,
    /// What its POV-Ray says it is (`povray --version`), or why it could not tell.
    pub povray: Result<String, String>,
    /// The povray.ini its POV-Ray reads (found from the rank's own environment), and its
    /// digest.
    pub povray_ini: Option<(PathBuf, FileDigest)>,
}

/// A file's SHA-256 on one machine, or why it could not be read there.
pub type FileDigest = Result<String, String>;

fn digests(files: &[PathBuf]) -> Vec<FileDigest> {
    (files.iter())
        .map(|f| file_sha256(f).map_err(|e| e.to_string()))
        .collect()
}

/// The povray.ini a POV-Ray started here would read, and its digest.
fn own_povray_ini() -> Option<(PathBuf, FileDigest)> {
    let env = crate::options::Environment::from_process().ok()?;
    let path = crate::options::povray_ini_file(&env)?;
    let digest = digests(std::slice::from_ref(&path)).remove(0);
    Some((path, digest))
}

/// Every worker rank's povray.ini against the manager's: the same bytes, or neither reads one.
/// Another povray.ini may set other options, and so change pixels.
pub fn check_povray_ini(
    manager: &Option<(PathBuf, FileDigest)>,
    ranks: &[Rank],
) -> Result<(), String> {
    let show = |i: &Option<(PathBuf, FileDigest)>| match i {
        None => "none".to_string(),
        Some((p, _)) => p.display().to_string(),
    };
    for r in ranks {
        let theirs = &r.hello.povray_ini;
        let same = match (manager, theirs) {
            (None, None) => true,
            (Some((_, Ok(a))), Some((_, Ok(b)))) => a == b,
            _ => false,
        };
        if !same {
            return Err(format!(
                "rank {} on {}: its POV-Ray reads the povray.ini {} and the manager's {}, which \
                 differ: every host must read the same povray.ini, or frames may differ",
                r.rank,
                r.hello.host,
                show(theirs),
                show(manager)
            ));
        }
    }
    Ok(())
}

/// The digests of `files` on each worker rank against the manager's (`mine`): a file a rank
/// cannot read, or reads with other bytes, is an error naming the file, the rank and its host.
/// Files the manager cannot read itself are left to the run to report.
pub fn check_files(
    files: &[PathBuf],
    mine: &[FileDigest],
    ranks: &[(&Rank, Vec<FileDigest>)],
) -> Result<(), String> {
    for (k, (file, digest)) in files.iter().zip(mine).enumerate() {
        let Ok(want) = digest else { continue };
        for (r, theirs) in ranks {
            let at = format!("rank {} on {}", r.rank, r.hello.host);
            match theirs.get(k) {
                Some(Ok(got)) if got == want => {}
                Some(Ok(got)) => {
                    return Err(format!(
                        "{at} reads another {} (SHA-256 {}..., the manager's {}...): every \
                         host must read the same files, or frames may differ",
                        file.display(),
                        &got[..12.min(got.len())],
                        &want[..12.min(want.len())]
                    ));
                }
                Some(Err(e)) => {
                    return Err(format!("{at} cannot read {}: {e}", file.display()));
                }
                None => return Err(format!("{at} did not check {}", file.display())),
            }
        }
    }
    Ok(())
}

/// Every worker rank's POV-Ray against the manager's (or, where the manager's cannot tell,
/// rank 1's): a different version or build may change pixels, so it is an error naming the
/// rank and its host.
pub fn check_versions(manager: &Result<String, String>, ranks: &[Rank]) -> Result<(), String> {
    let reference = match manager {
        Ok(v) => Some(("the manager", v.as_str())),
        Err(_) => {
            (ranks.first()).and_then(|r| r.hello.povray.as_deref().ok().map(|v| ("rank 1", v)))
        }
    };
    for r in ranks {
        let host = &r.hello.host;
        match (&r.hello.povray, reference) {
            (Err(e), _) => {
                return Err(format!("rank {} on {host}: no POV-Ray to run: {e}", r.rank));
            }
            (Ok(v), Some((who, want))) if v != want => {
                return Err(format!(
                    "rank {} on {host} runs {v:?}, {who} {want:?}: every host must run the same \
                     POV-Ray, or frames may differ",
                    r.rank
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// One worker rank as the manager sees it.
#[derive(Debug, Clone)]
pub struct Rank {
    pub rank: i32,
    pub hello: Hello,
}

#[derive(Serialize, Deserialize)]
struct AttemptMsg {
    key: u64,
    work: WorkTask,
    number: u32,
    dir: PathBuf,
    invocation: Invocation,
    timeout: Option<Duration>,
}

#[derive(Serialize, Deserialize)]
struct ResultMsg {
    key: u64,
    result: Result<(), Failure>,
    /// The output with the images' bytes taken out: they follow, one message each.
    output: WorkOutput,
}

enum Out {
    Attempt {
        rank: i32,
        /// The manager's scratch directory the attempt works in.
        scratch: PathBuf,
        bytes: Vec<u8>,
    },
    Cancel {
        rank: i32,
        key: u64,
    },
    /// Ask every worker rank for the digests of these files.
    Check {
        files: Vec<PathBuf>,
        reply: mpsc::Sender<Vec<(i32, Vec<FileDigest>)>>,
    },
    Stop,
}

type Pending = Arc<Mutex<HashMap<u64, oneshot::Sender<Attempted>>>>;

/// MPI on this process, initialised; `finish` (or drop) ends it.
pub struct Cluster {
    universe: Option<Universe>,
    comm: Option<std::thread::JoinHandle<()>>,
    out: Option<mpsc::Sender<Out>>,
    pub rank: i32,
    pub size: i32,
}

impl Cluster {
    /// Initialise MPI (only the thread that talks to the other ranks calls it after this).
    pub fn init() -> Result<Cluster, String> {
        let (universe, threading) = mpi::initialize_with_threading(Threading::Serialized)
            .ok_or("MPI was initialised already")?;
        if threading < Threading::Serialized {
            return Err(format!(
                "this MPI offers thread support {threading:?}; pipov needs Serialized"
            ));
        }
        let world = universe.world();
        Ok(Cluster {
            rank: world.rank(),
            size: world.size(),
            universe: Some(universe),
            comm: None,
            out: None,
        })
    }

    /// The manager's side: every worker's hello, then the executor that hands attempts to
    /// them. An error when there is no worker rank, or when a worker's POV-Ray is not the one
    /// `povray` names here ([`check_versions`]).
    pub fn manager(&mut self, povray: &std::path::Path) -> Result<MpiExecutor, String> {
        if self.size < 2 {
            return Err("under MPI pipov needs at least 2 ranks: a manager and a worker".into());
        }
        let world = SimpleCommunicator::world();
        let mut ranks = Vec::new();
        for r in 1..self.size {
            let (bytes, _) = (world.process_at_rank(r))
                .matched_probe_with_tag(TAG_HELLO)
                .matched_receive_vec::<u8>();
            let hello: Hello = serde_json::from_slice(&bytes)
                .map_err(|e| format!("rank {r} sent a garbled hello: {e}"))?;
            ranks.push(Rank { rank: r, hello });
        }
        let checked = check_versions(&povray_version(povray), &ranks)
            .and_then(|()| check_povray_ini(&own_povray_ini(), &ranks));
        let pending: Pending = Arc::default();
        let (tx, rx) = mpsc::channel();
        let p = pending.clone();
        let size = self.size;
        self.comm = Some(std::thread::spawn(move || manager_comm(rx, p, size)));
        self.out = Some(tx.clone());
        checked?;
        Ok(MpiExecutor(Arc::new(Shared {
            ranks,
            out: Mutex::new(tx),
            pending,
            next: AtomicU64::new(0),
        })))
    }

    /// Stop the workers (manager) and end MPI.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        if let Some(out) = self.out.take() {
            let _ = out.send(Out::Stop);
        }
        if let Some(comm) = self.comm.take() {
            let _ = comm.join();
        }
        drop(self.universe.take());
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The manager's thread that talks to the workers: sends what the pools queue and hands each
/// result to the attempt waiting for it.
fn manager_comm(rx: mpsc::Receiver<Out>, pending: Pending, size: i32) {
    let world = SimpleCommunicator::world();
    // What each rank has been sent of the scratch directories: (rank, file) -> (length, mtime).
    let mut shipped: HashMap<(i32, PathBuf), (u64, std::time::SystemTime)> = HashMap::new();
    loop {
        let mut busy = false;
        loop {
            match rx.try_recv() {
                Ok(Out::Attempt {
                    rank,
                    scratch,
                    bytes,
                }) => {
                    let to = world.process_at_rank(rank);
                    // The scratch files first (MPI keeps the order of two ranks' messages).
                    for (rel, stamp) in scratch_inputs(&scratch) {
                        let path = scratch.join(&rel);
                        if shipped.get(&(rank, path.clone())) == Some(&stamp) {
                            continue;
                        }
                        if let Ok(content) = std::fs::read(&path) {
                            to.send_with_tag(&file_message(&scratch, &rel, &content)[..], TAG_FILE);
                            shipped.insert((rank, path), stamp);
                        }
                    }
                    to.send_with_tag(&bytes[..], TAG_ATTEMPT);
                }
                Ok(Out::Cancel { rank, key }) => {
                    (world.process_at_rank(rank)).send_with_tag(&key.to_le_bytes()[..], TAG_CANCEL);
                }
                Ok(Out::Check { files, reply }) => {
                    let bytes = serde_json::to_vec(&files).expect("paths serialise");
                    for r in 1..size {
                        world
                            .process_at_rank(r)
                            .send_with_tag(&bytes[..], TAG_CHECK);
                    }
                    let answers = (1..size)
                        .map(|r| {
                            let (bytes, _) = (world.process_at_rank(r))
                                .matched_probe_with_tag(TAG_CHECKED)
                                .matched_receive_vec::<u8>();
                            let digests = serde_json::from_slice(&bytes)
                                .unwrap_or_else(|e| vec![Err(format!("a garbled answer: {e}"))]);
                            (r, digests)
                        })
                        .collect();
                    let _ = reply.send(answers);
                }
                Ok(Out::Stop) | Err(mpsc::TryRecvError::Disconnected) => {
                    for r in 1..size {
                        world.process_at_rank(r).send_with_tag(&[0u8][..], TAG_STOP);
                    }
                    return;
                }
                Err(mpsc::TryRecvError::Empty) => break,
            }
            busy = true;
        }
        while let Some(m) = world
            .any_process()
            .immediate_matched_probe_with_tag(TAG_RESULT)
        {
            busy = true;
            let (bytes, status) = m.matched_receive_vec::<u8>();
            let from = world.process_at_rank(status.source_rank());
            let attempted = match serde_json::from_slice::<ResultMsg>(&bytes) {
                Ok(mut msg) => {
                    // The images follow from the same rank, in order (MPI does not reorder
                    // messages between two ranks).
                    for image in &mut msg.output.images {
                        image.bytes = from
                            .matched_probe_with_tag(TAG_IMAGE)
                            .matched_receive_vec()
                            .0;
                    }
                    Some((
                        msg.key,
                        Attempted {
                            output: msg.output,
                            result: msg.result,
                        },
                    ))
                }
                Err(_) => None,
            };
            if let Some((key, attempted)) = attempted {
                let waiting = pending.lock().expect("not poisoned").remove(&key);
                if let Some(tx) = waiting {
                    let _ = tx.send(attempted);
                }
            }
        }
        if !busy {
            std::thread::sleep(Duration::from_micros(500));
        }
    }
}

/// The manager's executor: a pool whose workers are slots on the worker ranks.
#[derive(Clone)]
pub struct MpiExecutor(Arc<Shared>);

struct Shared {
    ranks: Vec<Rank>,
    out: Mutex<mpsc::Sender<Out>>,
    pending: Pending,
    next: AtomicU64,
}

impl std::fmt::Debug for MpiExecutor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiExecutor")
            .field("ranks", &self.0.ranks)
            .finish()
    }
}

impl MpiExecutor {
    /// The worker ranks, as they said hello.
    pub fn ranks(&self) -> &[Rank] {
        &self.0.ranks
    }

    /// Each rank's slots for a phase that asks for `jobs` POV-Ray processes on this machine:
    /// the user's `--jobs` per rank, or as many per core of the rank's machine as the phase
    /// asks per core here.
    pub fn slots(&self, jobs: usize) -> Vec<(i32, usize)> {
        let here = super::cores();
        (self.0.ranks.iter())
            .map(|r| (r.rank, machine(r).slots(jobs, here)))
            .collect()
    }

    /// Where its tasks run: every worker rank's slots, the cores of every worker host, each
    /// host once.
    pub fn deployment(&self) -> Deployment {
        Deployment::ranks(super::cores(), self.0.ranks.iter().map(machine).collect())
    }
}

/// A worker rank as the deployment counts it.
fn machine(r: &Rank) -> WorkerMachine {
    WorkerMachine {
        host: r.hello.host.clone(),
        cores: r.hello.cores,
        jobs: r.hello.jobs,
    }
}

impl Executor for MpiExecutor {
    fn check_inputs(&self, files: &[PathBuf]) -> Result<(), String> {
        let (reply, answers) = mpsc::channel();
        let out = self.0.out.lock().expect("not poisoned").clone();
        let sent = out.send(Out::Check {
            files: files.to_vec(),
            reply,
        });
        let lost = || "the worker ranks did not answer the check of the scene's files".to_string();
        let answers = sent
            .ok()
            .and_then(|()| answers.recv().ok())
            .ok_or_else(lost)?;
        let ranks: Vec<(&Rank, Vec<FileDigest>)> = (answers.into_iter())
            .filter_map(|(r, d)| Some((self.0.ranks.iter().find(|k| k.rank == r)?, d)))
            .collect();
        check_files(files, &digests(files), &ranks)
    }

    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        let slots = self.slots(config.jobs);
        let ranks: Vec<i32> = (slots.iter())
            .flat_map(|&(r, n)| std::iter::repeat_n(r, n))
            .collect();
        let config = PoolConfig {
            jobs: ranks.len(),
            ..config
        };
        let places = (ranks.iter())
            .map(|&rank| Place {
                rank,
                host: (self.0.ranks.iter())
                    .find(|r| r.rank == rank)
                    .map_or_else(String::new, |r| r.hello.host.clone()),
            })
            .collect();
        let attempter = Arc::new(Remote {
            exec: self.0.clone(),
            ranks,
            places,
        });
        Pool::start(tasks, config.clone(), worker_builder(&config), attempter)
    }
}

/// The attempts of one pool, each sent to the rank of the pool's worker that took it.
struct Remote {
    exec: Arc<Shared>,
    /// The rank of each of the pool's workers.
    ranks: Vec<i32>,
    /// And its host.
    places: Vec<Place>,
}

impl Attempter for Remote {
    fn place(&self, worker: usize) -> Option<Place> {
        self.places.get(worker % self.places.len().max(1)).cloned()
    }

    fn attempt(&self, a: Attempt) -> Pin<Box<dyn Future<Output = Attempted> + Send>> {
        let exec = self.exec.clone();
        let rank = self.ranks[a.worker % self.ranks.len()];
        Box::pin(async move {
            let key = exec.next.fetch_add(1, Ordering::Relaxed);
            let (tx, rx) = oneshot::channel();
            exec.pending.lock().expect("not poisoned").insert(key, tx);
            let msg = AttemptMsg {
                key,
                work: a.work,
                number: a.number,
                dir: a.dir,
                invocation: a.invocation,
                timeout: a.timeout,
            };
            let bytes = serde_json::to_vec(&msg).expect("an attempt serialises");
            let out = exec.out.lock().expect("not poisoned").clone();
            let scratch = msg.dir.parent().map(PathBuf::from).unwrap_or_default();
            if out
                .send(Out::Attempt {
                    rank,
                    scratch,
                    bytes,
                })
                .is_err()
            {
                return Attempted::failed(Failure::Spawn {
                    error: format!("rank {rank}: the manager stopped talking to it"),
                });
            }
            let mut kill = a.kill;
            let mut rx = rx;
            tokio::select! {
                got = &mut rx => got.unwrap_or_else(|_| lost(rank)),
                _ = &mut kill => {
                    let _ = out.send(Out::Cancel { rank, key });
                    // The worker stops its POV-Ray and answers, unless it is gone too: Ctrl-C
                    // on mpirun stops every rank at once, and kills those still there a second
                    // later, so the manager does not wait long to clean up.
                    match tokio::time::timeout(CANCEL_ANSWER, rx).await {
                        Ok(got) => got.unwrap_or_else(|_| lost(rank)),
                        Err(_) => Attempted::failed(Failure::Cancelled),
                    }
                }
            }
        })
    }
}

fn lost(rank: i32) -> Attempted {
    Attempted::failed(Failure::Spawn {
        error: format!("rank {rank} sent no result"),
    })
}

/// A worker rank's life: say hello (with what `povray` says it is), then run the manager's attempts (several at once, as
/// they come) until it says stop. Returns the process's exit code.
pub fn worker(cluster: Cluster, jobs: Option<usize>, povray: &std::path::Path) -> i32 {
    let world = SimpleCommunicator::world();
    let hello = Hello {
        host: mpi::environment::processor_name().unwrap_or_default(),
        cores: super::cores(),
        jobs,
        povray: povray_version(povray),
        povray_ini: own_povray_ini(),
    };
    let bytes = serde_json::to_vec(&hello).expect("a hello serialises");
    world
        .process_at_rank(0)
        .send_with_tag(&bytes[..], TAG_HELLO);
    let (cmd_tx, cmd_rx) = tokio::sync::mpsc::unbounded_channel::<Cmd>();
    let (res_tx, res_rx) = mpsc::channel::<(u64, Attempted)>();
    let runner = std::thread::spawn(move || run_attempts(cmd_rx, res_tx));
    let manager = world.process_at_rank(0);
    let mut copies = ScratchCopies::default();
    loop {
        let mut busy = false;
        if let Some(m) = manager.immediate_matched_probe() {
            busy = true;
            let (bytes, status) = m.matched_receive_vec::<u8>();
            match status.tag() {
                TAG_ATTEMPT => match serde_json::from_slice::<AttemptMsg>(&bytes) {
                    Ok(msg) => {
                        if let Some(scratch) = msg.dir.parent() {
                            copies.prepare(scratch);
                        }
                        let _ = cmd_tx.send(Cmd::Attempt(Box::new(msg)));
                    }
                    Err(e) => eprintln!("pipov: rank {}: a garbled attempt: {e}", cluster.rank),
                },
                TAG_CANCEL => {
                    if let Ok(key) = <[u8; 8]>::try_from(&bytes[..]) {
                        let _ = cmd_tx.send(Cmd::Cancel(u64::from_le_bytes(key)));
                    }
                }
                TAG_FILE => {
                    if let Err(e) = copies.receive(&bytes) {
                        eprintln!("pipov: rank {}: {e}", cluster.rank);
                    }
                }
                TAG_CHECK => {
                    let answer = match serde_json::from_slice::<Vec<PathBuf>>(&bytes) {
                        Ok(files) => digests(&files),
                        Err(e) => vec![Err(format!("a garbled list of files: {e}"))],
                    };
                    let bytes = serde_json::to_vec(&answer).expect("digests serialise");
                    manager.send_with_tag(&bytes[..], TAG_CHECKED);
                }
                _ => {
                    let _ = cmd_tx.send(Cmd::Stop);
                    break;
                }
            }
        }
        while let Ok((key, attempted)) = res_rx.try_recv() {
            busy = true;
            send_result(&world, key, attempted);
        }
        if !busy {
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    let _ = runner.join();
    copies.remove();
    // Results of attempts stopped by the stop are not wanted any more.
    drop(cluster);
    0
}

/// The files in a run's scratch directory that a worker's POV-Ray may read (the pass scenes,
/// their includes and INI files), by path relative to it, with their length and mtime: not the
/// attempts' own directories (`t<task>-a<attempt>`) nor the run's own marks.
fn scratch_inputs(scratch: &std::path::Path) -> Vec<(PathBuf, (u64, std::time::SystemTime))> {
    let own = |name: &str| {
        let attempt = name.strip_prefix('t').and_then(|r| r.split_once("-a"));
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        attempt.is_some_and(|(t, a)| digits(t) && digits(a))
            || [super::scratch::SCRATCH_OWNER, super::scratch::SCRATCH_KEEP].contains(&name)
            || name == super::CHILDREN_FILE
    };
    let mut found = Vec::new();
    let mut dirs = vec![PathBuf::new()];
    while let Some(rel) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(scratch.join(&rel)) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            if rel.as_os_str().is_empty() && own(&name.to_string_lossy()) {
                continue;
            }
            let Ok(meta) = e.metadata() else { continue };
            let path = rel.join(&name);
            if meta.is_dir() {
                dirs.push(path);
            } else if meta.is_file() {
                let mtime = meta.modified().unwrap_or(std::time::UNIX_EPOCH);
                found.push((path, (meta.len(), mtime)));
            }
        }
    }
    found.sort();
    found
}

/// One scratch file for a worker: the header's length (4 bytes, little-endian), the header
/// (the scratch directory and the file's path in it, JSON), then the file's bytes.
fn file_message(scratch: &std::path::Path, rel: &std::path::Path, content: &[u8]) -> Vec<u8> {
    let header = serde_json::to_vec(&(scratch, rel)).expect("paths serialise");
    let mut m = (header.len() as u32).to_le_bytes().to_vec();
    m.extend_from_slice(&header);
    m.extend_from_slice(content);
    m
}

/// A worker rank's copies of the manager's scratch directories, for a host that does not see
/// them: the manager's marks its directory with its owner file, so a directory without one
/// here is not the manager's, and the rank keeps a copy at the same path (mode 0700), each
/// file written whole under a temporary name and renamed (ranks on one host write the same
/// bytes). Removed when the rank stops.
#[derive(Default)]
pub struct ScratchCopies {
    /// Each scratch directory seen, and whether this rank keeps a copy of it.
    roots: BTreeMap<PathBuf, bool>,
}

impl ScratchCopies {
    /// Before an attempt in `scratch`: whether this host sees the manager's directory, and if
    /// not, a copy of it (with whatever files the manager sent).
    pub fn prepare(&mut self, scratch: &std::path::Path) -> bool {
        if let Some(&copy) = self.roots.get(scratch) {
            return copy;
        }
        let theirs = scratch.join(super::scratch::SCRATCH_OWNER).is_file();
        let copy = !theirs
            && std::fs::DirBuilder::new()
                .recursive(true)
                .mode(0o700)
                .create(scratch)
                .is_ok();
        self.roots.insert(scratch.to_path_buf(), copy);
        copy
    }

    /// A [`file_message`]: written into the copy, if this rank keeps one.
    pub fn receive(&mut self, message: &[u8]) -> Result<(), String> {
        let garbled = || "a garbled scratch file from the manager".to_string();
        let len =
            <[u8; 4]>::try_from(message.get(..4).ok_or_else(garbled)?).map_err(|_| garbled())?;
        let end = 4 + u32::from_le_bytes(len) as usize;
        let header = message.get(4..end).ok_or_else(garbled)?;
        let (scratch, rel): (PathBuf, PathBuf) =
            serde_json::from_slice(header).map_err(|_| garbled())?;
        let inside = rel
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside || !scratch.is_absolute() {
            return Err(format!(
                "{}: not a file of a scratch directory",
                rel.display()
            ));
        }
        if !self.prepare(&scratch) {
            return Ok(());
        }
        let path = scratch.join(&rel);
        let write = || -> std::io::Result<()> {
            let dir = path.parent().unwrap_or(&scratch);
            std::fs::DirBuilder::new()
                .recursive(true)
                .mode(0o700)
                .create(dir)?;
            let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
            std::io::Write::write_all(&mut tmp, &message[end..])?;
            tmp.persist(&path).map_err(|e| e.error)?;
            Ok(())
        };
        write().map_err(|e| format!("cannot copy {}: {e}", path.display()))
    }

    /// Remove the copies.
    pub fn remove(&mut self) {
        for (root, copy) in std::mem::take(&mut self.roots) {
            if copy {
                let _ = std::fs::remove_dir_all(root);
            }
        }
    }
}

fn send_result(world: &SimpleCommunicator, key: u64, attempted: Attempted) {
    let mut output = attempted.output;
    let images: Vec<Vec<u8>> = (output.images.iter_mut())
        .map(|i| std::mem::take(&mut i.bytes))
        .collect();
    let msg = ResultMsg {
        key,
        result: attempted.result,
        output,
    };
    let bytes = serde_json::to_vec(&msg).expect("a result serialises");
    let manager = world.process_at_rank(0);
    manager.send_with_tag(&bytes[..], TAG_RESULT);
    for image in images {
        manager.send_with_tag(&image[..], TAG_IMAGE);
    }
}

enum Cmd {
    Attempt(Box<AttemptMsg>),
    Cancel(u64),
    Stop,
}

/// The worker's attempts, on a runtime of their own: each as the local executor runs it.
fn run_attempts(
    mut rx: tokio::sync::mpsc::UnboundedReceiver<Cmd>,
    results: mpsc::Sender<(u64, Attempted)>,
) {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a tokio runtime");
    rt.block_on(async move {
        let mut kills: BTreeMap<u64, oneshot::Sender<()>> = BTreeMap::new();
        let mut running = tokio::task::JoinSet::new();
        loop {
            tokio::select! {
                cmd = rx.recv() => match cmd {
                    Some(Cmd::Attempt(msg)) => {
                        let (kill_tx, kill) = oneshot::channel();
                        kills.insert(msg.key, kill_tx);
                        let results = results.clone();
                        let AttemptMsg { key, work, number, dir, invocation, timeout } = *msg;
                        running.spawn(async move {
                            let attempted = match dir.parent().is_some_and(|p| p.is_dir()) {
                                true => {
                                    Processes.attempt(Attempt {
                                        work,
                                        number,
                                        worker: 0,
                                        dir,
                                        invocation,
                                        timeout,
                                        kill,
                                    })
                                    .await
                                }
                                false => Attempted::failed(Failure::Spawn {
                                    error: format!(
                                        "{}: the manager's scratch directory is not on this \
                                         host (set TMPDIR to a directory every host shares)",
                                        dir.display()
                                    ),
                                }),
                            };
                            let _ = results.send((key, attempted));
                            key
                        });
                    }
                    Some(Cmd::Cancel(key)) => {
                        if let Some(kill) = kills.remove(&key) {
                            let _ = kill.send(());
                        }
                    }
                    Some(Cmd::Stop) | None => {
                        for (_, kill) in std::mem::take(&mut kills) {
                            let _ = kill.send(());
                        }
                        while running.join_next().await.is_some() {}
                        return;
                    }
                },
                Some(Ok(key)) = running.join_next() => {
                    kills.remove(&key);
                }
            }
        }
    });
}

#[cfg(test)]
mod tests;
