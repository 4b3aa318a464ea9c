//! The iceoryx2 channels of a run.
//!
//! Each worker slot has two one-way channels, `jobs` (coordinator to
//! worker) and `results` (worker to coordinator). A channel is a
//! publish-subscribe service of bincode bytes (`[u8]`, dynamic slices)
//! paired with an event service for wake-ups. Names:
//! `gaitfarm/<run>/w<slot>.<generation>/{jobs,results}[/wake]`; a replaced
//! worker gets a new generation and so fresh services.
//!
//! The coordinator creates every service ([`coordinator_link`]) before it
//! starts the worker, which opens them ([`worker_link`]). Services never
//! overflow: a full buffer makes the sender retry for at most
//! [`SEND_TIMEOUT`], then fail. The coordinator keeps at most `in_flight`
//! batches per worker, so buffers of `in_flight + SPARE` never fill in
//! normal operation.

use std::marker::PhantomData;
use std::path::PathBuf;
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;

use crate::run::{Run, RunId};
use crate::{FromWorker, Message, ToWorker};

type Ipc = ipc::Service;

/// How long a send waits for room in a full receive buffer before failing.
pub const SEND_TIMEOUT: Duration = Duration::from_secs(10);

/// Buffer slots beyond the in-flight batches (hello, stage, shutdown).
pub const SPARE: usize = 4;

/// A channel operation that failed: what was being done, on what, and
/// why in terms a user can act on (see [`crate::diagnose`]). iceoryx2's
/// own account is kept for `{:?}` only.
#[derive(Debug, thiserror::Error)]
#[error("cannot {action} {target}: {explanation}")]
pub struct ChannelError {
    pub kind: ErrorKind,
    action: String,
    target: String,
    explanation: String,
    /// iceoryx2's error, as it describes itself (not shown to users).
    pub detail: String,
}

/// What kind of operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    Node,
    Service,
    Send,
    /// The receiver is gone (the peer process exited).
    NoReceiver,
    Receive,
    Decode,
    Wait,
}

impl ChannelError {
    /// An iceoryx2 failure, explained by the state of the machine.
    fn iceoryx2(
        kind: ErrorKind,
        action: impl Into<String>,
        target: impl Into<String>,
        state_dir: &std::path::Path,
        source: impl std::fmt::Debug,
    ) -> ChannelError {
        let detail = format!("{source:?}");
        ChannelError {
            kind,
            action: action.into(),
            target: target.into(),
            explanation: crate::diagnose::explain(&detail, state_dir),
            detail,
        }
    }
}

/// Sizes of a run's channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelParams {
    /// Batches in flight per worker.
    pub in_flight: usize,
}

impl ChannelParams {
    fn buffer(&self) -> usize {
        self.in_flight.max(1) + SPARE
    }
}

/// Extra buffer slots of a `results` channel: a worker streams a batch's
/// outputs in several messages (see [`crate::FromWorker::Results`]).
pub const STREAM_SLACK: usize = 16;

/// An iceoryx2 node of a run, and the run it belongs to.
#[derive(Debug)]
pub struct RunNode {
    run: Run,
    node: Node<Ipc>,
}

impl RunNode {
    /// Creates a node named `name` under the run's configuration.
    pub fn new(run: &Run, name: &str) -> Result<RunNode, ChannelError> {
        let err = |e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(
                ErrorKind::Node,
                "create the iceoryx2 node",
                name,
                run.state().path(),
                e,
            )
        };
        let node_name = NodeName::new(name).map_err(|e| err(&e))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&run.config())
            // The binaries handle their own signals (and die of them).
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| err(&e))?;
        crate::run::make_segments_private(run);
        Ok(RunNode {
            run: run.clone(),
            node,
        })
    }

    pub fn run(&self) -> &Run {
        &self.run
    }

    fn state_dir(&self) -> &std::path::Path {
        self.run.state().path()
    }

    /// Removes what dead nodes of this run left (after a worker died).
    pub fn cleanup_dead_nodes(&self) {
        let _ = self.node.try_cleanup_dead_nodes();
    }
}

/// The sending half of a channel.
#[derive(Debug)]
pub struct Sender<M> {
    service: String,
    state_dir: PathBuf,
    publisher: Publisher<Ipc, [u8], ()>,
    notifier: Notifier<Ipc>,
    _message: PhantomData<fn(M)>,
}

/// The receiving half of a channel.
#[derive(Debug)]
pub struct Receiver<M> {
    service: String,
    state_dir: PathBuf,
    subscriber: Subscriber<Ipc, [u8], ()>,
    listener: Listener<Ipc>,
    _message: PhantomData<fn() -> M>,
}

/// The coordinator's ends of one worker's channels.
#[derive(Debug)]
pub struct CoordinatorLink {
    pub jobs: Sender<ToWorker>,
    pub results: Receiver<FromWorker>,
}

/// A worker's ends of its channels.
#[derive(Debug)]
pub struct WorkerLink {
    pub jobs: Receiver<ToWorker>,
    pub results: Sender<FromWorker>,
}

/// Creates the services of worker `slot`, generation `generation`, and the
/// coordinator's ports on them. Call before starting the worker.
pub fn coordinator_link(
    node: &RunNode,
    slot: u32,
    generation: u32,
    params: ChannelParams,
) -> Result<CoordinatorLink, ChannelError> {
    let base = base_name(node.run().id(), slot, generation);
    let jobs = params.buffer();
    let results = params.buffer() + STREAM_SLACK;
    Ok(CoordinatorLink {
        jobs: Sender::new(node, &format!("{base}/jobs"), Some(jobs))?,
        results: Receiver::new(node, &format!("{base}/results"), Some(results))?,
    })
}

/// Opens the services the coordinator created for worker `slot`.
pub fn worker_link(node: &RunNode, slot: u32, generation: u32) -> Result<WorkerLink, ChannelError> {
    let base = base_name(node.run().id(), slot, generation);
    Ok(WorkerLink {
        jobs: Receiver::new(node, &format!("{base}/jobs"), None)?,
        results: Sender::new(node, &format!("{base}/results"), None)?,
    })
}

fn base_name(run: &RunId, slot: u32, generation: u32) -> String {
    format!("gaitfarm/{run}/w{slot}.{generation}")
}

/// Opens (`create` is `None`) or creates (with this receive buffer) a
/// channel's data and wake-up services.
struct Services {
    data: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, [u8], ()>,
    wake: iceoryx2::service::port_factory::event::PortFactory<Ipc>,
}

/// Event id sent when a dead notifier is cleaned up (wakes the receiver).
const NOTIFIER_DEAD: usize = 1;

impl Services {
    fn new(node: &RunNode, name: &str, create: Option<usize>) -> Result<Services, ChannelError> {
        let action = if create.is_some() {
            "create the iceoryx2 service"
        } else {
            "open the iceoryx2 service"
        };
        let err = |service: &str, e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(ErrorKind::Service, action, service, node.state_dir(), e)
        };
        let service_name = |s: &str| ServiceName::new(s).map_err(|e| err(s, &e));
        let wake_name = format!("{name}/wake");

        let data = node
            .node
            .service_builder(&service_name(name)?)
            .publish_subscribe::<[u8]>()
            .enable_safe_overflow(false);
        let data = match create {
            Some(buffer) => data
                .subscriber_max_buffer_size(buffer)
                .history_size(0)
                .max_publishers(1)
                .max_subscribers(1)
                .max_nodes(3)
                .create()
                .map_err(|e| err(name, &e))?,
            None => data.open().map_err(|e| err(name, &e))?,
        };

        let wake = node
            .node
            .service_builder(&service_name(&wake_name)?)
            .event();
        let wake = match create {
            Some(_) => wake
                .max_notifiers(1)
                .max_listeners(1)
                .max_nodes(3)
                .notifier_dead_event(EventId::new(NOTIFIER_DEAD))
                .create()
                .map_err(|e| err(&wake_name, &e))?,
            None => wake.open().map_err(|e| err(&wake_name, &e))?,
        };
        Ok(Services { data, wake })
    }
}

fn backpressure(info: &BackpressureInfo) -> BackpressureAction {
    if info.elapsed_time < SEND_TIMEOUT {
        BackpressureAction::Retry
    } else {
        BackpressureAction::DiscardDataAndFail
    }
}

impl<M: Message> Sender<M> {
    fn new(node: &RunNode, name: &str, create: Option<usize>) -> Result<Self, ChannelError> {
        let services = Services::new(node, name, create)?;
        let err = |e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(
                ErrorKind::Service,
                "open a sender on",
                name,
                node.state_dir(),
                e,
            )
        };
        let publisher = services
            .data
            .publisher_builder()
            .initial_max_slice_len(4096)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .max_loaned_samples(1)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .set_backpressure_handler(backpressure)
            .create()
            .map_err(|e| err(&e))?;
        let notifier = services
            .wake
            .notifier_builder()
            .create()
            .map_err(|e| err(&e))?;
        Ok(Sender {
            service: name.to_owned(),
            state_dir: node.state_dir().to_owned(),
            publisher,
            notifier,
            _message: PhantomData,
        })
    }

    /// Sends a message and wakes the receiver. Fails when the receiver is
    /// not connected or its buffer stayed full for [`SEND_TIMEOUT`].
    pub fn send(&self, message: &M) -> Result<(), ChannelError> {
        let bytes = crate::encode(message);
        let err = |e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(
                ErrorKind::Send,
                "send on",
                &self.service,
                &self.state_dir,
                e,
            )
        };
        let sample = self
            .publisher
            .loan_slice_uninit(bytes.len())
            .map_err(|e| err(&e))?;
        let sample = sample.write_from_slice(&bytes);
        let reached = sample.send().map_err(|e| err(&e))?;
        if reached == 0 {
            return Err(ChannelError {
                kind: ErrorKind::NoReceiver,
                action: "send on".into(),
                target: self.service.clone(),
                explanation: "nobody is receiving (the process at the other end exited)".into(),
                detail: String::new(),
            });
        }
        self.notifier.notify().map_err(|e| err(&e))?;
        Ok(())
    }

    /// The service name, for messages.
    pub fn service(&self) -> &str {
        &self.service
    }
}

impl<M: Message> Receiver<M> {
    fn new(node: &RunNode, name: &str, create: Option<usize>) -> Result<Self, ChannelError> {
        let services = Services::new(node, name, create)?;
        let err = |e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(
                ErrorKind::Service,
                "open a receiver on",
                name,
                node.state_dir(),
                e,
            )
        };
        let subscriber = services
            .data
            .subscriber_builder()
            .create()
            .map_err(|e| err(&e))?;
        let listener = services
            .wake
            .listener_builder()
            .create()
            .map_err(|e| err(&e))?;
        Ok(Receiver {
            service: name.to_owned(),
            state_dir: node.state_dir().to_owned(),
            subscriber,
            listener,
            _message: PhantomData,
        })
    }

    /// Takes every message that has arrived, oldest first, without waiting.
    /// Clears pending wake-ups first, so none is lost for a later message.
    pub fn drain(&self) -> Result<Vec<M>, ChannelError> {
        let err = |kind, action: &str, e: &dyn std::fmt::Debug| {
            ChannelError::iceoryx2(kind, action, &self.service, &self.state_dir, e)
        };
        self.listener
            .try_wait(|_| {})
            .map_err(|e| err(ErrorKind::Wait, "wait for wake-ups on", &e))?;
        let mut messages = Vec::new();
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| err(ErrorKind::Receive, "receive on", &e))?;
            let Some(sample) = sample else {
                return Ok(messages);
            };
            let message = crate::decode::<M>(sample.payload()).map_err(|source| ChannelError {
                kind: ErrorKind::Decode,
                action: "decode a message on".into(),
                target: self.service.clone(),
                explanation: source.to_string(),
                detail: format!("{source:?}"),
            })?;
            messages.push(message);
        }
    }

    /// The service name, for messages.
    pub fn service(&self) -> &str {
        &self.service
    }
}

/// Waits on several receivers at once (an iceoryx2 `WaitSet`).
pub struct Waiter<'w, 'a> {
    waitset: &'w WaitSet<Ipc>,
    state_dir: PathBuf,
    _guards: Vec<WaitSetGuard<'w, 'a, Ipc>>,
}

impl std::fmt::Debug for Waiter<'_, '_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Waiter")
            .field("attachments", &self._guards.len())
            .finish()
    }
}

impl Waiter<'_, '_> {
    /// Blocks until some receiver was woken or `timeout` passed; returns
    /// whether any was woken. Drain the receivers afterwards.
    pub fn wait(&self, timeout: Duration) -> Result<bool, ChannelError> {
        let mut woken = false;
        self.waitset
            .wait_and_process_once_with_timeout(
                |_| {
                    woken = true;
                    CallbackProgression::Continue
                },
                timeout,
            )
            .map_err(|e| {
                ChannelError::iceoryx2(ErrorKind::Wait, "wait", "for wake-ups", &self.state_dir, e)
            })?;
        Ok(woken)
    }
}

/// Runs `f` with a [`Waiter`] over `receivers` (at least one).
pub fn with_waiter<M, R>(
    receivers: &[&Receiver<M>],
    f: impl FnOnce(&Waiter<'_, '_>) -> R,
) -> Result<R, ChannelError> {
    let state_dir = receivers
        .first()
        .map_or_else(PathBuf::new, |r| r.state_dir.clone());
    let wait_err = |e: &dyn std::fmt::Debug| {
        ChannelError::iceoryx2(ErrorKind::Wait, "create", "a WaitSet", &state_dir, e)
    };
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| wait_err(&e))?;
    let guards = receivers
        .iter()
        .map(|r| waitset.attach_notification(&r.listener))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| wait_err(&e))?;
    let waiter = Waiter {
        waitset: &waitset,
        state_dir: state_dir.clone(),
        _guards: guards,
    };
    Ok(f(&waiter))
}
