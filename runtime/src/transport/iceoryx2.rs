//! The iceoryx2 transport: the project's publish-subscribe ports (`crate::ipc`) as runner
//! channels; with the `event` strategy a receiver blocks on its channel's listener.

use std::fmt::Debug;
use std::time::Duration;

use anyhow::{Context, Result};
use iceoryx2::prelude::ZeroCopySend;

use super::{FrameRx, FrameTx, Offer};
use crate::ipc::ports::QueueFull;
use crate::ipc::{Rx, Tx};

impl<T: Debug + ZeroCopySend + Copy + 'static> FrameTx<T> for Tx<T> {
    fn send(&self, frame: &T) -> Result<()> {
        Tx::send(self, *frame)
    }

    fn send_quiet(&self, frame: &T) -> Result<()> {
        Tx::send_quiet(self, *frame)
    }

    fn offer(&self, frame: &T) -> Result<Offer> {
        match Tx::send(self, *frame) {
            Ok(()) => Ok(Offer::Sent),
            Err(e) if e.downcast_ref::<QueueFull>().is_some() => Ok(Offer::Full),
            Err(e) => Err(e),
        }
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> FrameRx<T> for Rx<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        Rx::try_recv(self)
    }

    fn has_pending(&self) -> Result<bool> {
        Rx::has_pending(self)
    }

    fn block(&self, slice: Duration) -> Result<bool> {
        match self.listener.as_ref() {
            Some(l) => {
                l.timed_wait(|_| {}, slice)
                    .with_context(|| format!("waiting on {:?}", self.channel))?;
                Ok(true)
            }
            None => Ok(false),
        }
    }
}
