//! Where the controller's link goes: the twin in this process, or a `mammoth serve` (or the
//! rover) over UDP.

/// Where the controller's link goes.
#[derive(Clone, Debug, PartialEq)]
pub enum LinkSpec {
    /// The twin in this process, in lockstep.
    InProcess,
    /// `mammoth serve` (or the rover) at this address.
    Udp(std::net::SocketAddr),
}

impl std::str::FromStr for LinkSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "in-process" {
            return Ok(Self::InProcess);
        }
        let addr = s
            .strip_prefix("udp://")
            .ok_or_else(|| format!("`{s}` is neither `in-process` nor `udp://HOST:PORT`"))?;
        use std::net::ToSocketAddrs;
        addr.to_socket_addrs()
            .ok()
            .and_then(|mut a| a.next())
            .map(Self::Udp)
            .ok_or_else(|| format!("`{addr}` is not a HOST:PORT address"))
    }
}

impl std::fmt::Display for LinkSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InProcess => write!(f, "in-process"),
            Self::Udp(addr) => write!(f, "udp://{addr}"),
        }
    }
}
