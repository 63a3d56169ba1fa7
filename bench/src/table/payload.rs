//! The payload sweep's tables: both transports per frame size, and their ratio.

use std::fmt::Write;

use super::cells::{loop_row, x};
use crate::report::BenchReport;

/// The payload sweep: both transports per frame size, and how many times faster iceoryx2 is.
pub(super) fn payload_table(s: &mut String, r: &BenchReport) {
    let Some(first) = r.payload.first() else {
        return;
    };
    let _ = writeln!(
        s,
        "\n## Payload sweep: round trip (µs) against frame size\n"
    );
    let _ = writeln!(
        s,
        "Bare 4-hop lockstep loop, every frame padded to the size, {} wait, {} round trips per \
         size and transport. Per hop the sender writes every byte of the frame (in place in the \
         loaned iceoryx2 sample; into its buffer before the socket copies it into the kernel) \
         and the receiver reads one byte per 64-byte cache line (in place in the sample; in its \
         buffer after the socket copied it out). UDS here is a Unix stream socket (SOCK_STREAM): \
         datagrams of 256 KiB and more exceed an unprivileged socket buffer. Chart: bench.png.\n",
        first.strategy, first.steps
    );
    let _ = writeln!(
        s,
        "| frame | path | count | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|"
    );
    for p in &r.payload {
        let name = crate::payload::frame::size_name(p.bytes);
        loop_row(s, &name, "iceoryx2 (zero-copy)", &p.iceoryx2);
        loop_row(s, &name, "Unix stream socket", &p.uds);
    }
    let _ = writeln!(
        s,
        "\n| frame | UDS/iceoryx2 p50 | UDS/iceoryx2 p99 |\n|---|---|---|"
    );
    for p in &r.payload {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            crate::payload::frame::size_name(p.bytes),
            x(p.uds_over_iceoryx2_p50),
            x(p.uds_over_iceoryx2_p99)
        );
    }
}
