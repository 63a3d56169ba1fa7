//! Fixed-size stores of past frames, allocated once when a profile is compiled (no allocation
//! per step): a ring of the last `capacity` frames (delay) and an append-only log (replay).

/// The last `capacity` frames of `width` values each.
#[derive(Debug, Clone)]
pub struct FrameRing {
    width: usize,
    capacity: usize,
    data: Vec<f64>,
    /// Frames pushed so far (saturates at usize::MAX; only `min(filled, capacity)` matters).
    filled: usize,
    /// Slot of the newest frame.
    head: usize,
}

impl FrameRing {
    pub(crate) fn new(width: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            width,
            capacity,
            data: vec![0.0; width * capacity],
            filled: 0,
            head: capacity - 1,
        }
    }

    /// Stores a new frame (the oldest falls out when full).
    pub fn push(&mut self, frame: &[f64]) {
        self.head = (self.head + 1) % self.capacity;
        self.filled = self.filled.saturating_add(1);
        let w = self.width;
        self.newest_mut().copy_from_slice(&frame[..w]);
    }

    /// Overwrites the newest frame (pushes if there is none).
    pub fn replace_newest(&mut self, frame: &[f64]) {
        if self.filled == 0 {
            self.push(frame);
        } else {
            let w = self.width;
            self.newest_mut().copy_from_slice(&frame[..w]);
        }
    }

    fn newest_mut(&mut self) -> &mut [f64] {
        let s = self.head * self.width;
        &mut self.data[s..s + self.width]
    }

    /// The frame `back` pushes before the newest (0 = newest), or the oldest one kept when
    /// fewer exist. None when empty.
    pub fn back(&self, back: usize) -> Option<&[f64]> {
        if self.filled == 0 {
            return None;
        }
        let kept = self.filled.min(self.capacity);
        let back = back.min(kept - 1);
        let slot = (self.head + self.capacity - back) % self.capacity;
        let s = slot * self.width;
        Some(&self.data[s..s + self.width])
    }
}

/// An append-only log of at most `capacity` frames.
#[derive(Debug, Clone)]
pub struct FrameLog {
    width: usize,
    capacity: usize,
    data: Vec<f64>,
    len: usize,
}

impl FrameLog {
    pub(crate) fn new(width: usize, capacity: usize) -> Self {
        Self {
            width,
            capacity,
            data: vec![0.0; width * capacity],
            len: 0,
        }
    }

    /// Appends a frame; false (and nothing stored) when full.
    pub fn append(&mut self, frame: &[f64]) -> bool {
        if self.len == self.capacity {
            return false;
        }
        let s = self.len * self.width;
        self.data[s..s + self.width].copy_from_slice(&frame[..self.width]);
        self.len += 1;
        true
    }

    /// Frames stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no frame is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Frame i modulo the number stored (None when empty).
    pub fn cyclic(&self, i: usize) -> Option<&[f64]> {
        if self.len == 0 {
            return None;
        }
        let s = (i % self.len) * self.width;
        Some(&self.data[s..s + self.width])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_reads_back_and_saturates_at_the_oldest() {
        let mut r = FrameRing::new(1, 3);
        assert!(r.back(0).is_none());
        r.push(&[1.0]);
        assert_eq!(r.back(2), Some(&[1.0][..]));
        r.push(&[2.0]);
        r.push(&[3.0]);
        r.push(&[4.0]);
        assert_eq!(r.back(0), Some(&[4.0][..]));
        assert_eq!(r.back(2), Some(&[2.0][..]));
        assert_eq!(r.back(9), Some(&[2.0][..]));
        r.replace_newest(&[5.0]);
        assert_eq!(r.back(0), Some(&[5.0][..]));
    }

    #[test]
    fn log_is_bounded_and_cyclic() {
        let mut l = FrameLog::new(2, 2);
        assert!(l.append(&[1.0, 2.0]));
        assert!(l.append(&[3.0, 4.0]));
        assert!(!l.append(&[5.0, 6.0]));
        assert_eq!(l.len(), 2);
        assert_eq!(l.cyclic(3), Some(&[3.0, 4.0][..]));
    }
}
