//! Which run token a recorder joins a loop with (pure). A loop whose roles a launcher started
//! carries its run token in every node name; the recorder takes the token from the loop's
//! token file (never from the node names), so a recorder without it is refused by the roles'
//! roll call like any squatter. Roles started by hand carry none, and neither does the
//! recorder (docs/security.md).

use cpsloop_common::naming::{node_role, RECORDER_ROLE};
use cpsloop_runtime::ipc::token::RunToken;

/// Why a recorder cannot join (yet).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JoinError {
    /// No node of the loop is alive yet: wait.
    #[error("no process of loop `{0}` is running yet")]
    NoLoop(String),
    /// The loop's nodes carry a run token and no token file could be read.
    #[error(
        "loop `{loop_id}` was started by a launcher (its nodes carry a run token) and its token \
         file could not be read: {why}"
    )]
    NoToken {
        /// The loop.
        loop_id: String,
        /// Why the token file could not be read.
        why: String,
    },
}

/// The token to join loop `loop_id` with, given the names of the live nodes on this machine
/// and the token file's content (`Err`: why it could not be read).
pub fn join_token(
    loop_id: &str,
    node_names: &[String],
    file: Result<RunToken, String>,
) -> Result<Option<RunToken>, JoinError> {
    let members: Vec<Option<&str>> = node_names
        .iter()
        .filter_map(|n| node_role(loop_id, n))
        .filter(|(role, _)| *role != RECORDER_ROLE)
        .map(|(_, token)| token)
        .collect();
    if members.is_empty() {
        return Err(JoinError::NoLoop(loop_id.into()));
    }
    if members.iter().all(Option::is_none) {
        return Ok(None);
    }
    file.map(Some).map_err(|why| JoinError::NoToken {
        loop_id: loop_id.into(),
        why,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn token(c: &str) -> RunToken {
        RunToken::parse(&c.repeat(32), "test").expect("token")
    }

    #[test]
    fn by_hand_loops_are_joined_without_a_token_and_launched_ones_with_the_files() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let by_hand = names(&["cpsloop/d/plant", "cpsloop/d/attacker", "other"]);
        assert_eq!(join_token("d", &by_hand, Ok(token("a"))), Ok(None));
        let launched = names(&[&format!("cpsloop/d/launcher@{}", "b".repeat(32))]);
        // The file's token, whatever the node names say: the roles' roll call judges it.
        assert_eq!(
            join_token("d", &launched, Ok(token("a"))),
            Ok(Some(token("a")))
        );
        let e = join_token("d", &launched, Err("not found".into())).unwrap_err();
        assert!(e.to_string().contains("not found"), "{e}");
        // Another loop's nodes and other recorders do not make a loop.
        let none = names(&["cpsloop/dd/plant", "cpsloop/d/recorder"]);
        assert_eq!(
            join_token("d", &none, Ok(token("a"))),
            Err(JoinError::NoLoop("d".into()))
        );
    }
}
