//! Counters of a link, for the run's metrics and the recording.

/// What a link has seen. Every datagram received lands in exactly one of `accepted`, `corrupt`,
/// `foreign`, `misrouted`, `stale`, `duplicate` and `out_of_order`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkStats {
    /// Packets sent.
    pub sent: u64,
    /// Packets received and used.
    pub accepted: u64,
    /// Datagrams refused as malformed (truncated, bad checksum, unknown kind, non-finite).
    pub corrupt: u64,
    /// Packets refused because they came from an address outside the session (a stranger, or a
    /// second client while one is in control).
    pub foreign: u64,
    /// Packets refused because their kind does not belong at the endpoint they reached (a rotary
    /// write sent to the linear manager, a reading sent to the hardware).
    pub misrouted: u64,
    /// Packets refused because their sender's epoch is one the receiver has already left (sent
    /// before the sender restarted).
    pub stale: u64,
    /// Packets refused because their sequence number was already seen.
    pub duplicate: u64,
    /// Packets refused because a newer one had already been accepted.
    pub out_of_order: u64,
    /// Packets known lost: gaps in the accepted sequence numbers.
    pub lost: u64,
    /// Depth frames dropped whole because a fragment of theirs never came.
    pub depth_frames_dropped: u64,
}

impl LinkStats {
    /// Datagrams received, whatever became of them.
    pub fn received(&self) -> u64 {
        self.accepted
            + self.corrupt
            + self.foreign
            + self.misrouted
            + self.stale
            + self.duplicate
            + self.out_of_order
    }

    /// The counters as (name, value) pairs, in the order above.
    pub fn named(&self) -> [(&'static str, u64); 10] {
        [
            ("sent", self.sent),
            ("accepted", self.accepted),
            ("corrupt", self.corrupt),
            ("foreign", self.foreign),
            ("misrouted", self.misrouted),
            ("stale", self.stale),
            ("duplicate", self.duplicate),
            ("out_of_order", self.out_of_order),
            ("lost", self.lost),
            ("depth_frames_dropped", self.depth_frames_dropped),
        ]
    }
}
