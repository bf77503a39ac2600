//! FBB addressing modes and the RS232-TO-FBB prefix, encoded and decoded (MAN p.18–22,
//! p.98–99; `fob-protocol.md` §4.2).

use super::Decoded;
use crate::error::{CommandError, CommandErrorKind, Error};

/// FBB addressing mode (MAN p.18–22; parameter 19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AddressingMode {
    /// Up to 14 units, prefix `F0 + addr`.
    #[default]
    Normal,
    /// Up to 30 units, prefixes `F0 + addr` (1..15) and `E0 + addr − 16` (16..30).
    Expanded,
    /// Up to 126 units, two-byte prefix `A0 addr` (fw ≥ 3.67).
    SuperExpanded,
}

impl AddressingMode {
    /// Highest unit address in this mode.
    pub const fn max_address(self) -> u8 {
        match self {
            AddressingMode::Normal => 14,
            AddressingMode::Expanded => 30,
            AddressingMode::SuperExpanded => 126,
        }
    }

    /// Reply length of EXAMINE 36 (flock status): one byte per address (MAN p.130).
    pub const fn flock_status_len(self) -> usize {
        match self {
            AddressingMode::Normal => 14,
            AddressingMode::Expanded => 30,
            AddressingMode::SuperExpanded => 126,
        }
    }

    /// Reply length of EXAMINE 50 (auto-configuration, MAN p.131–134).
    pub const fn auto_config_len(self) -> usize {
        match self {
            AddressingMode::Normal => 5,
            AddressingMode::Expanded => 7,
            AddressingMode::SuperExpanded => 19,
        }
    }
}

/// An RS232-TO-FBB destination (MAN p.98–99; `fob-protocol.md` §4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Address {
    mode: AddressingMode,
    addr: u8,
}

impl Address {
    /// A unit address in the given addressing mode; 1..=14 / 1..=30 / 1..=126.
    /// In expanded mode address 15 is the prefix `0xFF` (MAN p.98; `fob-protocol.md` §16).
    pub fn new(mode: AddressingMode, addr: u8) -> Result<Address, Error> {
        if addr == 0 || addr > mode.max_address() {
            return Err(Error::InvalidArgument(
                "FBB address out of range for the addressing mode",
            ));
        }
        Ok(Address { mode, addr })
    }

    /// A normal-mode address 1..=14.
    pub fn normal(addr: u8) -> Result<Address, Error> {
        Address::new(AddressingMode::Normal, addr)
    }

    /// The unit address.
    pub const fn addr(self) -> u8 {
        self.addr
    }

    /// The addressing mode.
    pub const fn mode(self) -> AddressingMode {
        self.mode
    }

    /// The prefix bytes and their count (1 or 2).
    pub const fn prefix(self) -> ([u8; 2], usize) {
        match self.mode {
            AddressingMode::Normal => ([0xF0 + self.addr, 0], 1),
            AddressingMode::Expanded if self.addr <= 15 => ([0xF0 + self.addr, 0], 1),
            AddressingMode::Expanded => ([0xE0 + (self.addr - 16), 0], 1),
            AddressingMode::SuperExpanded => ([0xA0, self.addr], 2),
        }
    }

    /// Decode the RS232-TO-FBB prefix at the start of `buf`, the inverse of
    /// [`Address::prefix`]: `Complete { value: None, len: 0 }` when the first byte is no
    /// prefix in `mode`. `expanded_ff_is_address_15` is
    /// [`Options::expanded_ff_is_address_15`](crate::Options::expanded_ff_is_address_15)
    /// (MAN p.98; `fob-protocol.md` §16).
    pub fn decode_prefix(
        buf: &[u8],
        mode: AddressingMode,
        expanded_ff_is_address_15: bool,
    ) -> Result<Decoded<Option<Address>>, CommandError> {
        let Some(&first) = buf.first() else {
            return Ok(Decoded::NeedMore);
        };
        let addr = match (mode, first) {
            (AddressingMode::SuperExpanded, 0xA0) => {
                let Some(&addr) = buf.get(1) else {
                    return Ok(Decoded::NeedMore);
                };
                let address = Address::new(mode, addr).map_err(|_| CommandError {
                    kind: CommandErrorKind::InvalidAddress { byte: addr },
                    len: 2,
                })?;
                return Ok(Decoded::Complete {
                    value: Some(address),
                    len: 2,
                });
            }
            (AddressingMode::Normal | AddressingMode::Expanded, 0xF1..=0xFE) => first - 0xF0,
            (AddressingMode::Expanded, 0xFF) if expanded_ff_is_address_15 => 15,
            (AddressingMode::Expanded, 0xE0..=0xEE) => first - 0xE0 + 16,
            _ => {
                return Ok(Decoded::Complete {
                    value: None,
                    len: 0,
                });
            }
        };
        Ok(Decoded::Complete {
            value: Some(Address { mode, addr }),
            len: 1,
        })
    }
}
