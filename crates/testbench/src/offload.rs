//! A run's file output handed to a worker thread of its own: the run's loop only copies each
//! step's values into a batch; laying them out, encoding and writing happen on the worker, in
//! order, so the bytes are those of writing them in the loop. `trajectory.csv` and `run.mcap`
//! go this way.
//!
//! A batch is sent once it holds `batch_len` items; at most `in_flight` batches wait between
//! the two threads (when the disk is slower than the run, the run waits). An error ends the
//! worker; it is reported by the next [`Offload::push`] or by [`Offload::finish`].

use formation_sim::error::{SimError, output_error};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

/// What the worker thread does with each batch.
pub trait Sink<T>: Send + 'static {
    /// Lays out and writes `batch`, in order.
    fn take(&mut self, batch: &[T]) -> Result<(), SimError>;
}

/// The run's end of a worker thread that feeds items of type `T` to a [`Sink`] `S`.
pub struct Offload<T, S> {
    batch: Vec<T>,
    batch_len: usize,
    to_worker: Option<SyncSender<Vec<T>>>,
    worker: Option<JoinHandle<Result<S, SimError>>>,
    /// The file the sink writes, naming it in errors about the thread itself.
    path: PathBuf,
}

impl<T: Send + 'static, S: Sink<T>> Offload<T, S> {
    /// Starts the worker thread `name` that feeds `sink` with batches of `batch_len` items (at
    /// least one), at most `in_flight` batches waiting.
    pub fn start(
        name: &str,
        path: &Path,
        batch_len: usize,
        in_flight: usize,
        mut sink: S,
    ) -> Result<Self, SimError> {
        let (to_worker, batches) = sync_channel::<Vec<T>>(in_flight);
        let worker = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || -> Result<S, SimError> {
                for batch in batches {
                    sink.take(&batch)?;
                }
                Ok(sink)
            })
            .map_err(|e| output_error(path, format!("cannot start its writer thread: {e}")))?;
        let batch_len = batch_len.max(1);
        Ok(Offload {
            batch: Vec::with_capacity(batch_len),
            batch_len,
            to_worker: Some(to_worker),
            worker: Some(worker),
            path: path.to_path_buf(),
        })
    }

    /// Queues `item`; sends the batch when it is full.
    pub fn push(&mut self, item: T) -> Result<(), SimError> {
        self.batch.push(item);
        if self.batch.len() >= self.batch_len {
            self.send()?;
        }
        Ok(())
    }

    /// Hands the batch to the worker; if the worker has stopped, its error.
    fn send(&mut self) -> Result<(), SimError> {
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(self.batch_len));
        match &self.to_worker {
            Some(tx) if tx.send(batch).is_ok() => Ok(()),
            // The worker ended early, which only an error makes it do.
            _ => Err(self
                .join()
                .err()
                .unwrap_or_else(|| output_error(&self.path, "its writer thread stopped early"))),
        }
    }

    /// Closes the channel and waits for the worker: its sink once every batch is taken.
    fn join(&mut self) -> Result<S, SimError> {
        self.to_worker = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(done)) => done,
            Some(Err(_)) => Err(output_error(&self.path, "its writer thread panicked")),
            None => Err(output_error(
                &self.path,
                "its writer thread had already stopped",
            )),
        }
    }

    /// Sends the items still held and waits for the worker: the sink, every item taken, for
    /// what the file needs after the last step (a flush, a summary section).
    pub fn finish(mut self) -> Result<S, SimError> {
        if !self.batch.is_empty() {
            self.send()?;
        }
        self.join()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keeps what it takes; fails on the item `fail_at`.
    struct Keep {
        seen: Vec<u32>,
        fail_at: Option<u32>,
    }

    impl Sink<u32> for Keep {
        fn take(&mut self, batch: &[u32]) -> Result<(), SimError> {
            for &v in batch {
                if Some(v) == self.fail_at {
                    return Err(output_error(Path::new("out/x"), "disk full"));
                }
                self.seen.push(v);
            }
            Ok(())
        }
    }

    fn start(batch_len: usize, fail_at: Option<u32>) -> Offload<u32, Keep> {
        let sink = Keep {
            seen: Vec::new(),
            fail_at,
        };
        Offload::start("test", Path::new("out/x"), batch_len, 2, sink).unwrap()
    }

    #[test]
    fn every_item_reaches_the_sink_in_order() {
        for batch_len in [0, 1, 7, 1000] {
            let mut o = start(batch_len, None);
            for v in 0..100 {
                o.push(v).unwrap();
            }
            assert_eq!(o.finish().unwrap().seen, (0..100).collect::<Vec<_>>());
        }
    }

    #[test]
    fn the_sinks_error_is_reported_by_push_or_finish() {
        let mut o = start(3, Some(5));
        let mut first = None;
        for v in 0..10_000 {
            if let Err(e) = o.push(v) {
                first = Some(e);
                break;
            }
        }
        let e = match first {
            Some(e) => e,
            None => o.finish().err().expect("the error reaches finish"),
        };
        let msg = e.to_string();
        assert!(msg.contains("out/x") && msg.contains("disk full"), "{msg}");
    }
}
