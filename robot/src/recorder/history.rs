//! The recorder thread's memory: the last minute of frames and the keyframes that let a replay
//! start inside it, in rings allocated once at start-up.

use super::frame::{LoopSnapshot, TickFrame};
use super::{ticks_in, RecorderFeed, KEYFRAME_EVERY_S, WINDOW_S};
use std::collections::VecDeque;

/// The frames and keyframes of the last [`WINDOW_S`] (and one keyframe interval more, so that a
/// recording aligned on a keyframe still spans the whole window).
pub struct History {
    frames: VecDeque<TickFrame>,
    keyframes: VecDeque<LoopSnapshot>,
    /// Times the frames stopped being consecutive (the recorder thread fell behind): what came
    /// before a gap cannot be replayed past it, so it is forgotten.
    pub gaps: u64,
}

/// A replayable stretch: the loop's state, then every tick after it.
pub struct Stretch {
    pub keyframe: LoopSnapshot,
    pub frames: Vec<TickFrame>,
}

impl History {
    /// A history for a loop at `rate_hz`, with all its memory allocated now.
    pub fn new(rate_hz: f64) -> Self {
        let frames = ticks_in(WINDOW_S + KEYFRAME_EVERY_S, rate_hz);
        let keyframes = (WINDOW_S / KEYFRAME_EVERY_S).ceil() as usize + 4;
        History {
            frames: VecDeque::with_capacity(frames),
            keyframes: VecDeque::with_capacity(keyframes),
            gaps: 0,
        }
    }

    /// Frames held now.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The newest frame.
    pub fn latest(&self) -> Option<&TickFrame> {
        self.frames.back()
    }

    /// Takes everything the loop pushed, keyframes first; `on_frame` sees each new frame.
    pub fn drain(&mut self, feed: &mut RecorderFeed, mut on_frame: impl FnMut(&TickFrame)) {
        while let Ok(keyframe) = feed.keyframes.pop() {
            self.push_keyframe(keyframe);
        }
        while let Ok(frame) = feed.frames.pop() {
            on_frame(&frame);
            self.push_frame(frame);
        }
    }

    pub fn push_keyframe(&mut self, keyframe: LoopSnapshot) {
        if self.keyframes.len() == self.keyframes.capacity() {
            self.keyframes.pop_front();
        }
        self.keyframes.push_back(keyframe);
        self.forget_unusable_keyframes();
    }

    pub fn push_frame(&mut self, frame: TickFrame) {
        if let Some(last) = self.frames.back() {
            if frame.tick != last.tick.wrapping_add(1) {
                self.gaps += 1;
                self.frames.clear();
            }
        }
        if self.frames.len() == self.frames.capacity() {
            self.frames.pop_front();
        }
        self.frames.push_back(frame);
        self.forget_unusable_keyframes();
    }

    /// A keyframe before the oldest frame's predecessor can never start a replay.
    fn forget_unusable_keyframes(&mut self) {
        let Some(oldest) = self.frames.front().map(|f| f.tick) else {
            return;
        };
        while self
            .keyframes
            .front()
            .is_some_and(|k| k.tick.saturating_add(1) < oldest)
        {
            self.keyframes.pop_front();
        }
    }

    /// The longest replayable stretch held: the oldest keyframe inside the window and every
    /// frame after it. None before the first keyframe has a frame after it.
    pub fn stretch(&self) -> Option<Stretch> {
        let oldest = self.frames.front()?.tick;
        let newest = self.frames.back()?.tick;
        let keyframe = self
            .keyframes
            .iter()
            .find(|k| k.tick.saturating_add(1) >= oldest && k.tick < newest)?;
        let skip = usize::try_from(keyframe.tick + 1 - oldest).ok()?;
        Some(Stretch {
            keyframe: keyframe.clone(),
            frames: self.frames.iter().skip(skip).copied().collect(),
        })
    }
}
