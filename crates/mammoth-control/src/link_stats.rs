//! Counters of a link, for the run's metrics and the recording.

/// What a link has seen. Every packet received lands in exactly one of `accepted`, `corrupt`,
/// `duplicate` and `out_of_order`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkStats {
    /// Packets sent.
    pub sent: u64,
    /// Packets received and used.
    pub accepted: u64,
    /// Packets refused as malformed (truncated, bad checksum, unknown kind, non-finite).
    pub corrupt: u64,
    /// Packets refused because their sequence number was already seen.
    pub duplicate: u64,
    /// Packets refused because a newer one had already been accepted.
    pub out_of_order: u64,
    /// Packets known lost: gaps in the accepted sequence numbers.
    pub lost: u64,
}

impl LinkStats {
    /// Packets received, whatever became of them.
    pub fn received(&self) -> u64 {
        self.accepted + self.corrupt + self.duplicate + self.out_of_order
    }
}
