//! Rendering off the UI thread.
//!
//! The UI sends the scene and the wanted size to a worker thread that owns a
//! [`Renderer`] (with its caches). The worker always renders the *latest*
//! request, dropping any that piled up while it was busy, and wakes the UI
//! when a frame is ready. So the UI never waits for the shader, and a fast
//! slider drag never queues up stale frames.
//!
//! Tests use the synchronous mode, which renders inside [`Worker::submit`].

use crate::lesson::misconception::{self, Misconception};
use crate::render::{Frame, Renderer};
use crate::scene::Scene;
use std::sync::mpsc::{Receiver, Sender, channel};

struct Job {
    lens: Option<Misconception>,
    /// [`Renderer::set_keep_cache`] for this frame.
    keep_cache: bool,
    scene: Scene,
    width: u32,
    height: u32,
    id: u64,
}

/// A finished frame and the request it answers.
pub struct Done {
    /// The request's id.
    pub id: u64,
    /// The scene it was rendered from.
    pub scene: Scene,
    /// The frame.
    pub frame: Frame,
}

/// The render worker.
pub struct Worker {
    tx: Option<Sender<Job>>,
    rx: Option<Receiver<Done>>,
    /// Frames the UI is done with, back to the render thread for reuse.
    spare: Option<Sender<Frame>>,
    sync: Option<(Renderer, Option<Done>)>,
    next_id: u64,
    in_flight: u64,
    /// Whether the frames submitted next keep the re-shade cache.
    keep_cache: bool,
}

impl Worker {
    /// A worker thread that wakes `ctx` when a frame is ready.
    #[must_use]
    pub fn spawn(ctx: egui::Context) -> Self {
        let (tx, job_rx) = channel::<Job>();
        let (done_tx, rx) = channel::<Done>();
        let (spare_tx, spare_rx) = channel::<Frame>();
        let spawned = std::thread::Builder::new()
            .name("lightlab-render".into())
            .spawn(move || {
                let mut renderer = Renderer::new(0);
                while let Ok(mut job) = job_rx.recv() {
                    // Only the newest request matters.
                    while let Ok(newer) = job_rx.try_recv() {
                        job = newer;
                    }
                    // The largest frame the UI has handed back since, if
                    // any: its buffers are written again instead of
                    // allocated. The others are dropped (the allocator
                    // hands their memory out again); when none has come
                    // back yet, a new frame is allocated.
                    let mut frame = spare_rx
                        .try_iter()
                        .max_by_key(|f| f.rgba.capacity())
                        .unwrap_or_default();
                    renderer.set_keep_cache(job.keep_cache);
                    render_job(
                        &mut renderer,
                        &job.scene,
                        job.width,
                        job.height,
                        job.lens,
                        &mut frame,
                    );
                    let done = Done {
                        id: job.id,
                        scene: job.scene,
                        frame,
                    };
                    if done_tx.send(done).is_err() {
                        break;
                    }
                    ctx.request_repaint();
                }
            });
        match spawned {
            Ok(_) => Self {
                tx: Some(tx),
                rx: Some(rx),
                spare: Some(spare_tx),
                sync: None,
                next_id: 0,
                in_flight: 0,
                keep_cache: true,
            },
            Err(_) => Self::synchronous(),
        }
    }

    /// A worker that renders immediately, on the calling thread (tests).
    #[must_use]
    pub fn synchronous() -> Self {
        Self {
            tx: None,
            rx: None,
            spare: None,
            sync: Some((Renderer::new(0), None)),
            next_id: 0,
            in_flight: 0,
            keep_cache: true,
        }
    }

    /// Whether the frames submitted from now on keep the renderer's
    /// re-shade cache (`true` at first): `false` for the frames of a camera
    /// or light drag, which no edit follows (see
    /// [`Renderer::set_keep_cache`]).
    pub fn set_keep_cache(&mut self, keep: bool) {
        self.keep_cache = keep;
    }

    /// Asks for a frame of `scene` at `width` x `height`; returns its id.
    pub fn submit(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        lens: Option<Misconception>,
    ) -> u64 {
        self.next_id += 1;
        let id = self.next_id;
        if let Some((r, slot)) = &mut self.sync {
            let mut frame = Frame::default();
            r.set_keep_cache(self.keep_cache);
            render_job(r, scene, width, height, lens, &mut frame);
            *slot = Some(Done {
                id,
                scene: scene.clone(),
                frame,
            });
            return id;
        }
        if let Some(tx) = &self.tx {
            let job = Job {
                lens,
                keep_cache: self.keep_cache,
                scene: scene.clone(),
                width,
                height,
                id,
            };
            if tx.send(job).is_ok() {
                self.in_flight = id;
            }
        }
        id
    }

    /// The newest finished frame, if one arrived since the last call.
    pub fn poll(&mut self) -> Option<Done> {
        if let Some((_, slot)) = &mut self.sync {
            return slot.take();
        }
        let rx = self.rx.as_ref()?;
        let mut last: Option<Done> = None;
        while let Ok(d) = rx.try_recv() {
            // An older frame that is never shown goes back for reuse.
            if let (Some(old), Some(tx)) = (last.replace(d), &self.spare) {
                let _ = tx.send(old.frame);
            }
        }
        last
    }

    /// Hands a frame the UI no longer shows back to the render thread,
    /// which renders a later frame into its buffers: a drag then allocates
    /// no frame buffers (each new one cost a page fault per 4 KiB).
    pub fn recycle(&self, frame: Frame) {
        if let Some(tx) = &self.spare {
            // A closed channel (the thread is gone) just drops the frame.
            let _ = tx.send(frame);
        }
    }

    /// True while a submitted frame has not arrived.
    #[must_use]
    pub fn busy(&self, last_received: u64) -> bool {
        self.sync.is_none() && self.in_flight > last_received
    }
}

/// Renders a frame, through the misconception lens when one is set (then
/// the shader's mistake replaces the correct shading; the stats stay those
/// of the correct frame, whose G-buffer is reused).
fn render_job(
    r: &mut Renderer,
    scene: &Scene,
    width: u32,
    height: u32,
    lens: Option<Misconception>,
    frame: &mut Frame,
) {
    crate::render::quality::render_frame_into(r, scene, width, height, frame);
    if let Some(bug) = lens {
        frame.rgba = misconception::render(scene, frame.width, frame.height, bug);
    }
}
