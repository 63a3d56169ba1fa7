//! Every frame that crosses a process boundary carries a stable, versioned iceoryx2 type name
//! (`cpsloop::<Type>.v<N>`): iceoryx2 compares it when a port opens a service, so a process
//! built from a different frame layout is refused instead of misreading bytes. That only holds
//! while a layout change bumps the version, which this test checks: the layout of each frame
//! (size, alignment, and each field's offset and size) is compared with a table keyed by the
//! frame's versioned name.
//!
//! - A layout changed without a version bump: the entry of that name differs, and the test
//!   fails naming the frame, the table's layout and the frame's.
//! - A version bump: the new name is not in the table (and the old entry matches no frame), so
//!   the table's key changes with it, visibly in the diff; a bump of a layout that did not
//!   change is named as such.
//!
//! On a failure the test prints the table as the frames have it, ready to paste.

use std::mem::{align_of, offset_of, size_of};

use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, AttackerTelemetryBatch, CommandFrame, ConfigFrame,
    ControllerTelemetry, ControllerTelemetryBatch, Forward, HopStamps, NameBytes, PlantTelemetry,
    PlantTelemetryBatch, ProfileRequest, ProfileResponse, SensorFrame,
};
use cpsloop_common::telemetry::{AttackRecord, ControllerRecord, PlantRecord};
use iceoryx2::prelude::ZeroCopySend;

fn name<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` only returns the name the derive wrote; nothing is read or sent.
    unsafe { <T as ZeroCopySend>::type_name() }
}

/// A frame's layout: its iceoryx2 type name, size, alignment and (field, offset, size) of
/// each field in declaration order (and the Rust type's name, which is not part of it).
#[derive(Debug, Clone)]
struct Layout {
    rust: &'static str,
    name: &'static str,
    size: usize,
    align: usize,
    fields: Vec<(&'static str, usize, usize)>,
}

/// The size of the field `field` reaches (its type's, without naming the type).
fn field_size<T, F>(_field: fn(&T) -> &F) -> usize {
    size_of::<F>()
}

/// The layout of frame type `$t` with the fields listed, which must be all of its fields (a
/// field added to the type fails to compile here).
macro_rules! layout {
    ($t:ident { $($f:ident),* $(,)? }) => {{
        #[allow(dead_code)]
        fn every_field_is_listed(v: $t) {
            let $t { $($f: _),* } = v;
        }
        Layout {
            rust: stringify!($t),
            name: name::<$t>(),
            size: size_of::<$t>(),
            align: align_of::<$t>(),
            fields: vec![$((stringify!($f), offset_of!($t, $f), field_size(|v: &$t| &v.$f))),*],
        }
    }};
}

/// Every frame type that crosses processes, as this build lays it out.
fn frames() -> Vec<Layout> {
    vec![
        layout!(SensorFrame {
            seq,
            step,
            t,
            mode,
            n,
            flags,
            _pad,
            x,
            stamps
        }),
        layout!(CommandFrame {
            seq,
            step,
            v,
            event,
            number,
            stamps
        }),
        layout!(ActuatorFrame {
            seq,
            step,
            v,
            rho_u,
            event,
            _pad,
            stamps
        }),
        layout!(HopStamps {
            plant_send,
            attacker_sensor,
            controller_recv,
            controller_send,
            attacker_actuator,
        }),
        layout!(PlantTelemetry {
            record,
            stamps,
            plant_recv,
            rejected_frames,
            lost_frames,
            deadline_misses,
            late_frames,
            fault_dropped,
            flags,
            _pad,
            forged_frames,
        }),
        layout!(AttackerTelemetry {
            record,
            lost_frames,
            profile_name,
            sender,
            sensor_recv,
            sensor_stamps,
            forwards,
            forward_count,
            _pad,
            late_commands,
            lost_commands,
            fault_dropped_sensor,
            fault_dropped_actuator,
            forged_sensor,
            forged_commands,
        }),
        layout!(Forward {
            seq,
            v,
            rho_u,
            command_recv,
            sent,
            flags,
            _pad
        }),
        layout!(ControllerTelemetry {
            record,
            rejected_frames,
            lost_frames,
            recv,
            sent,
            fault_dropped,
            forged_frames
        }),
        layout!(PlantTelemetryBatch { len, _pad, items }),
        layout!(AttackerTelemetryBatch { len, _pad, items }),
        layout!(ControllerTelemetryBatch { len, _pad, items }),
        layout!(ProfileRequest {
            at_step,
            at_t,
            at_kind,
            len,
            token,
            text
        }),
        layout!(ProfileResponse {
            step,
            t,
            accepted,
            index,
            len,
            replaced,
            replaced_name,
            message
        }),
        layout!(NameBytes { bytes }),
        layout!(PlantRecord {
            step,
            t,
            mode,
            n,
            x,
            u_s,
            d
        }),
        layout!(AttackRecord {
            step,
            x_attacked,
            v,
            rho_u,
            profile
        }),
        layout!(ControllerRecord {
            step,
            nu,
            v,
            event,
            z,
            theta,
            big_phi,
            lambda,
            alpha_f,
            phi_hat,
            upsilon,
            h1,
        }),
        layout!(ConfigFrame {
            digest,
            len,
            _pad,
            text
        }),
    ]
}

/// The layouts the versioned names stand for: (name, size, align, [(field, offset, size)]).
/// Change an entry only together with its version.
type Entry = (
    &'static str,
    usize,
    usize,
    &'static [(&'static str, usize, usize)],
);

const TABLE: &[Entry] = &[
    (
        "cpsloop::SensorFrame.v1",
        144,
        8,
        &[
            ("seq", 0, 8),
            ("step", 8, 8),
            ("t", 16, 8),
            ("mode", 24, 4),
            ("n", 28, 4),
            ("flags", 32, 4),
            ("_pad", 36, 4),
            ("x", 40, 64),
            ("stamps", 104, 40),
        ],
    ),
    (
        "cpsloop::CommandFrame.v2",
        72,
        8,
        &[
            ("seq", 0, 8),
            ("step", 8, 8),
            ("v", 16, 8),
            ("event", 24, 4),
            ("number", 28, 4),
            ("stamps", 32, 40),
        ],
    ),
    (
        "cpsloop::ActuatorFrame.v1",
        80,
        8,
        &[
            ("seq", 0, 8),
            ("step", 8, 8),
            ("v", 16, 8),
            ("rho_u", 24, 8),
            ("event", 32, 4),
            ("_pad", 36, 4),
            ("stamps", 40, 40),
        ],
    ),
    (
        "cpsloop::HopStamps.v1",
        40,
        8,
        &[
            ("plant_send", 0, 8),
            ("attacker_sensor", 8, 8),
            ("controller_recv", 16, 8),
            ("controller_send", 24, 8),
            ("attacker_actuator", 32, 8),
        ],
    ),
    (
        "cpsloop::PlantTelemetry.v4",
        208,
        8,
        &[
            ("record", 0, 104),
            ("stamps", 104, 40),
            ("plant_recv", 144, 8),
            ("rejected_frames", 152, 8),
            ("lost_frames", 160, 8),
            ("deadline_misses", 168, 8),
            ("late_frames", 176, 8),
            ("fault_dropped", 184, 8),
            ("flags", 192, 4),
            ("_pad", 196, 4),
            ("forged_frames", 200, 8),
        ],
    ),
    (
        "cpsloop::AttackerTelemetry.v4",
        384,
        8,
        &[
            ("record", 0, 96),
            ("lost_frames", 96, 8),
            ("profile_name", 104, 64),
            ("sender", 168, 16),
            ("sensor_recv", 184, 8),
            ("sensor_stamps", 192, 40),
            ("forwards", 232, 96),
            ("forward_count", 328, 4),
            ("_pad", 332, 4),
            ("late_commands", 336, 8),
            ("lost_commands", 344, 8),
            ("fault_dropped_sensor", 352, 8),
            ("fault_dropped_actuator", 360, 8),
            ("forged_sensor", 368, 8),
            ("forged_commands", 376, 8),
        ],
    ),
    (
        "cpsloop::Forward.v1",
        48,
        8,
        &[
            ("seq", 0, 8),
            ("v", 8, 8),
            ("rho_u", 16, 8),
            ("command_recv", 24, 8),
            ("sent", 32, 8),
            ("flags", 40, 4),
            ("_pad", 44, 4),
        ],
    ),
    (
        "cpsloop::ControllerTelemetry.v4",
        424,
        8,
        &[
            ("record", 0, 376),
            ("rejected_frames", 376, 8),
            ("lost_frames", 384, 8),
            ("recv", 392, 8),
            ("sent", 400, 8),
            ("fault_dropped", 408, 8),
            ("forged_frames", 416, 8),
        ],
    ),
    (
        "cpsloop::PlantTelemetryBatch.v4",
        3336,
        8,
        &[("len", 0, 4), ("_pad", 4, 4), ("items", 8, 3328)],
    ),
    (
        "cpsloop::AttackerTelemetryBatch.v4",
        6152,
        8,
        &[("len", 0, 4), ("_pad", 4, 4), ("items", 8, 6144)],
    ),
    (
        "cpsloop::ControllerTelemetryBatch.v4",
        6792,
        8,
        &[("len", 0, 4), ("_pad", 4, 4), ("items", 8, 6784)],
    ),
    (
        "cpsloop::ProfileRequest.v1",
        16440,
        8,
        &[
            ("at_step", 0, 8),
            ("at_t", 8, 8),
            ("at_kind", 16, 4),
            ("len", 20, 4),
            ("token", 24, 32),
            ("text", 56, 16384),
        ],
    ),
    (
        "cpsloop::ProfileResponse.v1",
        1120,
        8,
        &[
            ("step", 0, 8),
            ("t", 8, 8),
            ("accepted", 16, 4),
            ("index", 20, 4),
            ("len", 24, 4),
            ("replaced", 28, 4),
            ("replaced_name", 32, 64),
            ("message", 96, 1024),
        ],
    ),
    ("cpsloop::NameBytes.v1", 64, 1, &[("bytes", 0, 64)]),
    (
        "cpsloop::PlantRecord.v1",
        104,
        8,
        &[
            ("step", 0, 8),
            ("t", 8, 8),
            ("mode", 16, 4),
            ("n", 20, 4),
            ("x", 24, 64),
            ("u_s", 88, 8),
            ("d", 96, 8),
        ],
    ),
    (
        "cpsloop::AttackRecord.v1",
        96,
        8,
        &[
            ("step", 0, 8),
            ("x_attacked", 8, 64),
            ("v", 72, 8),
            ("rho_u", 80, 8),
            ("profile", 88, 4),
        ],
    ),
    (
        "cpsloop::ControllerRecord.v1",
        376,
        8,
        &[
            ("step", 0, 8),
            ("nu", 8, 8),
            ("v", 16, 8),
            ("event", 24, 4),
            ("z", 32, 64),
            ("theta", 96, 64),
            ("big_phi", 160, 64),
            ("lambda", 224, 64),
            ("alpha_f", 288, 64),
            ("phi_hat", 352, 8),
            ("upsilon", 360, 8),
            ("h1", 368, 8),
        ],
    ),
    // The roles' resolved scenarios before step 0 (proc/config_check.rs). It has no versioned
    // name: iceoryx2 compares its Rust path, which a layout change leaves as it is; this entry
    // catches such a change here.
    (
        "cpsloop_common::frames::ConfigFrame",
        65576,
        4,
        &[
            ("digest", 0, 32),
            ("len", 32, 4),
            ("_pad", 36, 4),
            ("text", 40, 65536),
        ],
    ),
];

fn entry_layout(e: &Entry) -> Layout {
    Layout {
        rust: "",
        name: e.0,
        size: e.1,
        align: e.2,
        fields: e.3.to_vec(),
    }
}

/// `layout` as a line of [`TABLE`] (for the failure message).
fn as_entry(l: &Layout) -> String {
    let fields: Vec<String> = l
        .fields
        .iter()
        .map(|(f, o, s)| format!("(\"{f}\", {o}, {s})"))
        .collect();
    format!(
        "(\"{}\", {}, {}, &[{}]),",
        l.name,
        l.size,
        l.align,
        fields.join(", ")
    )
}

/// Whether two layouts are the same but for the name.
fn same_shape(a: &Layout, b: &Layout) -> bool {
    (a.size, a.align, &a.fields) == (b.size, b.align, &b.fields)
}

impl PartialEq for Layout {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && same_shape(self, other)
    }
}

#[test]
fn frame_layouts_match_the_tables_entry_of_their_versioned_name() {
    let frames = frames();
    let table: Vec<Layout> = TABLE.iter().map(entry_layout).collect();
    let mut problems = Vec::new();
    // Versioned names, one per frame type (two types of one name would share a service type).
    let mut names: Vec<&str> = frames.iter().map(|f| f.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(
        names.len(),
        frames.len(),
        "a type name used twice: {frames:#?}"
    );
    for frame in &frames {
        // `cpsloop::<Type>.v<N>`, `<Type>` the Rust type's name (ConfigFrame has none).
        if frame.rust != "ConfigFrame" {
            let versioned = frame
                .name
                .strip_prefix(&format!("cpsloop::{}.v", frame.rust))
                .is_some_and(|v| v.parse::<u32>().is_ok());
            if !versioned {
                problems.push(format!(
                    "{}: the name of {} is not cpsloop::{}.v<N>",
                    frame.name, frame.rust, frame.rust
                ));
            }
        }
        match table.iter().find(|t| t.name == frame.name) {
            Some(t) if t == frame => {}
            Some(t) => problems.push(format!(
                "{}: the layout changed without a version bump (bump the type's version, then \
                 its entry here)\n  table: {}\n  frame: {}",
                frame.name,
                as_entry(t),
                as_entry(frame)
            )),
            None => {
                let old = table
                    .iter()
                    .find(|t| same_shape(t, frame) && !frames.iter().any(|f| f.name == t.name));
                problems.push(match old {
                    Some(old) => format!(
                        "{}: not in the table; {} has this very layout: a version bump without \
                         a layout change",
                        frame.name, old.name
                    ),
                    None => format!("{}: not in the table: {}", frame.name, as_entry(frame)),
                });
            }
        }
    }
    for t in &table {
        if !frames.iter().any(|f| f.name == t.name) {
            problems.push(format!(
                "{}: in the table, but no frame has that name",
                t.name
            ));
        }
    }
    let now: Vec<String> = frames.iter().map(as_entry).collect();
    assert!(
        problems.is_empty(),
        "{}\n\nthe frames as this build lays them out:\n{}",
        problems.join("\n"),
        now.join("\n")
    );
}
