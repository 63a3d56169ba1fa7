//! One client's subscriptions, and its answers to `subscribe` and `unsubscribe`. Pure.

use std::collections::BTreeMap;

use super::protocol::{ClientOp, Level};

/// What to tell or send a client after one of its requests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// A status message to send the client.
    Status(Level, String),
    /// A new subscription to this channel (send it what is latched on it).
    Subscribed(u32),
}

/// The subscriptions of one client: at most one per channel, ids unique while active.
#[derive(Debug, Default)]
pub struct Subscriptions {
    by_channel: BTreeMap<u32, u32>,
    by_id: BTreeMap<u32, u32>,
}

impl Subscriptions {
    /// The subscription id of `channel`, if the client subscribed to it.
    pub fn of_channel(&self, channel: u32) -> Option<u32> {
        self.by_channel.get(&channel).copied()
    }

    /// Whether the client subscribed to anything.
    pub fn is_empty(&self) -> bool {
        self.by_id.is_empty()
    }

    /// Applies `op`; `known`: whether a channel id was advertised.
    pub fn apply(&mut self, op: ClientOp, known: impl Fn(u32) -> bool) -> Vec<Reply> {
        let mut replies = Vec::new();
        let mut error = |m: String| replies.push(Reply::Status(Level::Error, m));
        let mut subscribed = Vec::new();
        match op {
            ClientOp::Subscribe(subs) => {
                for s in subs {
                    if !known(s.channel_id) {
                        error(format!("subscribe: unknown channel id {}", s.channel_id));
                    } else if self.by_id.contains_key(&s.id) {
                        error(format!("subscribe: subscription id {} is in use", s.id));
                    } else if self.by_channel.contains_key(&s.channel_id) {
                        error(format!(
                            "subscribe: channel {} already has a subscription",
                            s.channel_id
                        ));
                    } else {
                        self.by_id.insert(s.id, s.channel_id);
                        self.by_channel.insert(s.channel_id, s.id);
                        subscribed.push(Reply::Subscribed(s.channel_id));
                    }
                }
            }
            ClientOp::Unsubscribe(ids) => {
                for id in ids {
                    match self.by_id.remove(&id) {
                        Some(channel) => {
                            self.by_channel.remove(&channel);
                        }
                        None => error(format!("unsubscribe: unknown subscription id {id}")),
                    }
                }
            }
        }
        replies.extend(subscribed);
        replies
    }
}

#[cfg(test)]
mod tests {
    use super::super::protocol::Subscribe;
    use super::*;

    fn sub(id: u32, channel_id: u32) -> Subscribe {
        Subscribe { id, channel_id }
    }

    fn errors(r: &[Reply]) -> usize {
        r.iter()
            .filter(|r| matches!(r, Reply::Status(Level::Error, _)))
            .count()
    }

    #[test]
    fn subscribing_maps_channels_to_ids_and_unsubscribing_forgets_them() {
        let mut s = Subscriptions::default();
        let known = |c| (1..=9).contains(&c);
        let r = s.apply(ClientOp::Subscribe(vec![sub(10, 1), sub(11, 5)]), known);
        assert_eq!(r, vec![Reply::Subscribed(1), Reply::Subscribed(5)]);
        assert_eq!((s.of_channel(1), s.of_channel(5)), (Some(10), Some(11)));
        assert!(s.apply(ClientOp::Unsubscribe(vec![10]), known).is_empty());
        assert_eq!(s.of_channel(1), None);
        // The id is free again.
        assert_eq!(
            s.apply(ClientOp::Subscribe(vec![sub(10, 2)]), known).len(),
            1
        );
    }

    #[test]
    fn unknown_channels_reused_ids_and_unknown_unsubscriptions_are_errors() {
        let mut s = Subscriptions::default();
        let known = |c| c == 1 || c == 2;
        let r = s.apply(
            ClientOp::Subscribe(vec![sub(1, 99), sub(1, 1), sub(1, 2), sub(2, 1)]),
            known,
        );
        assert_eq!(errors(&r), 3);
        assert_eq!(s.of_channel(1), Some(1));
        assert_eq!(s.of_channel(2), None);
        assert_eq!(errors(&s.apply(ClientOp::Unsubscribe(vec![42]), known)), 1);
        assert!(!s.is_empty());
    }
}
