//! The in-memory transport: one queue per channel in one thread. `sim` runs the three role
//! runners over it in turn, so it executes the role processes' per-step code.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use anyhow::Result;

use super::{FrameRx, FrameTx};

/// Frames queued on a channel before the first allocation (lockstep has one in flight).
const CAPACITY: usize = 16;

/// One channel: both ends share the queue.
pub struct Queue<T>(Rc<RefCell<VecDeque<T>>>);

impl<T> Clone for Queue<T> {
    fn clone(&self) -> Self {
        Self(Rc::clone(&self.0))
    }
}

impl<T> Default for Queue<T> {
    fn default() -> Self {
        Self(Rc::new(RefCell::new(VecDeque::with_capacity(CAPACITY))))
    }
}

impl<T: Copy> FrameTx<T> for Queue<T> {
    fn send(&self, frame: &T) -> Result<()> {
        self.0.borrow_mut().push_back(*frame);
        Ok(())
    }
}

impl<T: Copy> FrameRx<T> for Queue<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        Ok(self.0.borrow_mut().pop_front())
    }

    fn has_pending(&self) -> Result<bool> {
        Ok(!self.0.borrow().is_empty())
    }
}
