//! What a Zenoh session sees of its loop through liveliness tokens: each role's session
//! declares `cpsloop/<id>/alive/<role>/<zid>`, each publisher `cpsloop/<id>/pub/<channel>/<zid>`.
//! There is no roll call over Zenoh (docs/zenoh.md): these tokens are how a
//! role sees its peers come and go, and how a second publisher on a channel is detected.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use cpsloop_common::naming::{Channel, ROOT};

/// Key expression of a role session's liveliness token.
pub fn alive_key(loop_id: &str, role: &str, zid: &str) -> String {
    format!("{ROOT}/{loop_id}/alive/{role}/{zid}")
}

/// Key expression of a publisher's liveliness token.
pub fn publisher_key(loop_id: &str, channel: Channel, zid: &str) -> String {
    format!("{ROOT}/{loop_id}/pub/{}/{zid}", channel.suffix())
}

/// The live tokens of one loop, updated from a liveliness subscriber's callback.
#[derive(Debug, Default)]
pub struct Peers {
    prefix: String,
    /// Role name → live session ids.
    alive: Mutex<BTreeMap<String, BTreeSet<String>>>,
    /// Channel suffix → live publisher session ids.
    publishers: Mutex<BTreeMap<String, BTreeSet<String>>>,
    /// Set once any channel had two publishers at the same time.
    duplicate: AtomicBool,
}

/// A token that appeared or went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// The token appeared.
    Put,
    /// The token went.
    Delete,
}

impl Peers {
    /// What the sessions of loop `loop_id` see (nothing yet).
    pub fn new(loop_id: &str) -> Self {
        Self {
            prefix: format!("{ROOT}/{loop_id}/"),
            ..Default::default()
        }
    }

    /// Takes in one liveliness sample's key.
    pub fn update(&self, key: &str, change: Change) {
        let Some(rest) = key.strip_prefix(&self.prefix) else {
            return;
        };
        let Some((kind_and_name, zid)) = rest.rsplit_once('/') else {
            return;
        };
        if let Some(role) = kind_and_name.strip_prefix("alive/") {
            apply(&self.alive, role, zid, change);
            match change {
                Change::Put => tracing::info!(role, zid, "zenoh peer alive"),
                Change::Delete => tracing::info!(role, zid, "zenoh peer gone"),
            }
        } else if let Some(channel) = kind_and_name.strip_prefix("pub/") {
            let n = apply(&self.publishers, channel, zid, change);
            if n > 1 {
                tracing::error!(channel, publishers = n, "a second publisher on a channel");
                self.duplicate.store(true, Ordering::Release);
            }
        }
    }

    /// Live publishers on `channel`.
    pub fn publishers(&self, channel: Channel) -> usize {
        count(&self.publishers, channel.suffix())
    }

    /// Live sessions of `role`.
    pub fn alive(&self, role: &str) -> usize {
        count(&self.alive, role)
    }

    /// The first channel with more than one publisher right now, and their session ids;
    /// cheap when there never was one (one atomic load).
    pub fn duplicate(&self) -> Option<(String, Vec<String>)> {
        if !self.duplicate.load(Ordering::Acquire) {
            return None;
        }
        let map = self.publishers.lock().unwrap_or_else(|p| p.into_inner());
        map.iter()
            .find(|(_, ids)| ids.len() > 1)
            .map(|(c, ids)| (c.clone(), ids.iter().cloned().collect()))
    }
}

impl Peers {
    /// Why the loop is refused when a channel has two publishers.
    pub fn refusal(&self) -> Option<String> {
        self.duplicate()
            .map(|(channel, ids)| self.refusal_text(&channel, &ids))
    }

    /// Why frames on `channel` are refused when it has two publishers (its subscriber
    /// cannot tell whose a frame is); as cheap as [`Peers::duplicate`] when there never was.
    pub fn refusal_on(&self, channel: Channel) -> Option<String> {
        if !self.duplicate.load(Ordering::Acquire) {
            return None;
        }
        let map = self.publishers.lock().unwrap_or_else(|p| p.into_inner());
        let ids: Vec<String> = map.get(channel.suffix())?.iter().cloned().collect();
        (ids.len() > 1).then(|| self.refusal_text(channel.suffix(), &ids))
    }

    fn refusal_text(&self, channel: &str, ids: &[String]) -> String {
        format!(
            "two publishers on {}{channel} (zenoh sessions {}): refusing a loop whose \
             frames may come from an intruder",
            self.prefix,
            ids.join(", ")
        )
    }
}

fn apply(
    map: &Mutex<BTreeMap<String, BTreeSet<String>>>,
    name: &str,
    zid: &str,
    change: Change,
) -> usize {
    let mut map = map.lock().unwrap_or_else(|p| p.into_inner());
    let ids = map.entry(name.to_string()).or_default();
    match change {
        Change::Put => ids.insert(zid.to_string()),
        Change::Delete => ids.remove(zid),
    };
    ids.len()
}

fn count(map: &Mutex<BTreeMap<String, BTreeSet<String>>>, name: &str) -> usize {
    let map = map.lock().unwrap_or_else(|p| p.into_inner());
    map.get(name).map_or(0, BTreeSet::len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_count_peers_and_a_second_publisher_is_a_duplicate() {
        let p = Peers::new("l1");
        p.update(&alive_key("l1", "controller", "aa"), Change::Put);
        p.update(&alive_key("other", "controller", "bb"), Change::Put);
        assert_eq!(p.alive("controller"), 1, "another loop's token is ignored");
        p.update(&publisher_key("l1", Channel::Command, "aa"), Change::Put);
        p.update(&publisher_key("l1", Channel::SensorTrue, "cc"), Change::Put);
        assert_eq!(p.publishers(Channel::Command), 1);
        assert_eq!(p.duplicate(), None);
        p.update(&publisher_key("l1", Channel::Command, "dd"), Change::Put);
        assert_eq!(
            p.duplicate(),
            Some(("command".into(), vec!["aa".into(), "dd".into()]))
        );
        assert_eq!(p.refusal_on(Channel::SensorTrue), None, "its own is one");
        let why = p.refusal_on(Channel::Command).expect("refused");
        assert!(why.starts_with("two publishers on cpsloop/l1/command (zenoh sessions aa, dd)"));
        p.update(&publisher_key("l1", Channel::Command, "dd"), Change::Delete);
        assert_eq!(p.duplicate(), None);
        p.update(&alive_key("l1", "controller", "aa"), Change::Delete);
        assert_eq!(p.alive("controller"), 0);
    }
}
