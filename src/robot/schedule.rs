//! Control schedules: which SMAs are heated in each actuation cycle of a path.
//!
//! A schedule is a comma-separated list of items `WHICH*COUNT` (`*COUNT` optional, 1 by
//! default), run in order: `"both*10,left*5,both*10"` is 25 cycles. `WHICH` is one of
//!
//! * `both`: the actuators a walk heats (`[gait] heated`, all of them by default);
//! * `left`: the SMA of actuator spec 0's mirror pair on the robot's left, the `+y` side of the
//!   placed robot (`+x` points forward, from the back feet to the front feet, and `y = z x x`,
//!   see [`crate::robot::placement`]: looking down with `x` forward, `+y` is on the left);
//! * `right`: the other SMA of that pair (the `-y` side);
//! * `none` (or `rest`): no SMA heated, the robot stands still for that cycle.
//!
//! Words are case-insensitive and blanks around words, counts and commas are ignored. The
//! total number of cycles is at most [`MAX_CYCLES`] (the walk's limit).

use super::walk::MAX_CYCLES;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// What one cycle heats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Which {
    /// The actuators a walk heats (`[gait] heated`, all by default): straight locomotion.
    Both,
    /// The `+y` (left) SMA of actuator spec 0's mirror pair.
    Left,
    /// The `-y` (right) SMA of that pair.
    Right,
    /// Nothing: the pose does not change.
    None,
}

impl Which {
    /// The schedule word (`none` for `rest` too).
    pub fn word(self) -> &'static str {
        match self {
            Which::Both => "both",
            Which::Left => "left",
            Which::Right => "right",
            Which::None => "none",
        }
    }

    /// The mirror image: `left` and `right` swapped.
    pub fn mirrored(self) -> Self {
        match self {
            Which::Left => Which::Right,
            Which::Right => Which::Left,
            w => w,
        }
    }
}

impl fmt::Display for Which {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.word())
    }
}

/// One item of a schedule: `count` cycles heating `which`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScheduleItem {
    /// What is heated.
    pub which: Which,
    /// Number of cycles (at least 1).
    pub count: usize,
}

/// Why a schedule does not parse. Items are numbered from 1.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ScheduleError {
    /// Nothing but blanks.
    #[error("the schedule is empty: give items such as \"both*10,left*5,both*10\"")]
    Empty,
    /// Two commas in a row, or a comma at either end.
    #[error("schedule item {index} is empty (two commas in a row, or a comma at an end)")]
    EmptyItem {
        /// 1-based item number.
        index: usize,
    },
    /// A word other than both, left, right, none or rest.
    #[error(
        "schedule item {index} '{item}': unknown word '{word}' (use both, left, right, none or rest)"
    )]
    UnknownWord {
        /// 1-based item number.
        index: usize,
        /// The whole item.
        item: String,
        /// The word.
        word: String,
    },
    /// A count that is not a whole number (or too large to be one).
    #[error("schedule item {index} '{item}': the count '{count}' is not a positive whole number")]
    BadCount {
        /// 1-based item number.
        index: usize,
        /// The whole item.
        item: String,
        /// The count as written.
        count: String,
    },
    /// A count of zero.
    #[error("schedule item {index} '{item}': the count is 0 (give 1 or more, or drop the item)")]
    ZeroCount {
        /// 1-based item number.
        index: usize,
        /// The whole item.
        item: String,
    },
    /// More cycles than [`MAX_CYCLES`].
    #[error("the schedule has {total} cycles, more than the limit of {max}")]
    TooManyCycles {
        /// Total cycles (saturated at `usize::MAX`).
        total: usize,
        /// The limit.
        max: usize,
    },
}

/// A control schedule: items run in order. Parse with [`str::parse`]; written back (by
/// `Display` and serde) in the canonical form `both*10,left*5` (`rest` as `none`, `*1` kept).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Schedule {
    items: Vec<ScheduleItem>,
}

impl Schedule {
    /// The items, in order.
    pub fn items(&self) -> &[ScheduleItem] {
        &self.items
    }

    /// Total number of cycles.
    pub fn cycles(&self) -> usize {
        self.items.iter().map(|i| i.count).sum()
    }

    /// What each cycle heats, cycle by cycle.
    pub fn expand(&self) -> impl Iterator<Item = Which> + '_ {
        self.items.iter().flat_map(|i| std::iter::repeat_n(i.which, i.count))
    }

    /// The mirror schedule (`left` and `right` swapped).
    pub fn mirrored(&self) -> Self {
        let items = self
            .items
            .iter()
            .map(|i| ScheduleItem { which: i.which.mirrored(), count: i.count })
            .collect();
        Self { items }
    }
}

impl Default for Schedule {
    /// `both*10,left*5,both*10`: straight, a turn, straight.
    fn default() -> Self {
        let item = |which, count| ScheduleItem { which, count };
        Self { items: vec![item(Which::Both, 10), item(Which::Left, 5), item(Which::Both, 10)] }
    }
}

fn parse_item(index: usize, raw: &str) -> Result<ScheduleItem, ScheduleError> {
    let item = raw.trim();
    if item.is_empty() {
        return Err(ScheduleError::EmptyItem { index });
    }
    let (word, count) = match item.split_once('*') {
        Some((w, c)) => (w.trim(), Some(c.trim())),
        None => (item, None),
    };
    let which = match word.to_ascii_lowercase().as_str() {
        "both" => Which::Both,
        "left" => Which::Left,
        "right" => Which::Right,
        "none" | "rest" => Which::None,
        _ => {
            return Err(ScheduleError::UnknownWord { index, item: item.into(), word: word.into() })
        }
    };
    let count = match count {
        None => 1,
        Some(c) => {
            let bad = || ScheduleError::BadCount { index, item: item.into(), count: c.into() };
            if c.is_empty() || !c.bytes().all(|b| b.is_ascii_digit()) {
                return Err(bad());
            }
            c.parse::<usize>().map_err(|_| bad())?
        }
    };
    if count == 0 {
        return Err(ScheduleError::ZeroCount { index, item: item.into() });
    }
    Ok(ScheduleItem { which, count })
}

impl FromStr for Schedule {
    type Err = ScheduleError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim().is_empty() {
            return Err(ScheduleError::Empty);
        }
        let items = s
            .split(',')
            .enumerate()
            .map(|(k, raw)| parse_item(k + 1, raw))
            .collect::<Result<Vec<_>, _>>()?;
        let total = items.iter().fold(0usize, |t, i| t.saturating_add(i.count));
        if total > MAX_CYCLES {
            return Err(ScheduleError::TooManyCycles { total, max: MAX_CYCLES });
        }
        Ok(Self { items })
    }
}

impl TryFrom<String> for Schedule {
    type Error = ScheduleError;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl From<Schedule> for String {
    fn from(s: Schedule) -> Self {
        s.to_string()
    }
}

impl fmt::Display for Schedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, i) in self.items.iter().enumerate() {
            let sep = if k == 0 { "" } else { "," };
            write!(f, "{sep}{}*{}", i.which, i.count)?;
        }
        Ok(())
    }
}

/// Most cycles between two outlines of the foot triangle in a path plot.
pub const MAX_OUTLINE_EVERY: usize = MAX_CYCLES;

/// The `[path]` section of a problem file (`activeweave path`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathSpec {
    /// The control schedule (default `"both*10,left*5,both*10"`); `--schedule` overrides it.
    pub schedule: Schedule,
    /// Draw the foot triangle every this many cycles in the path plot (default 5; the start
    /// and the end are always drawn).
    pub outline_every: usize,
}

impl Default for PathSpec {
    fn default() -> Self {
        Self { schedule: Schedule::default(), outline_every: 5 }
    }
}

impl PathSpec {
    /// Whether this is the default section (not written back into problem files).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Range checks that serde cannot express.
    pub fn validate(&self) -> Result<(), String> {
        crate::check::count_in("path.outline_every", self.outline_every, 1, MAX_OUTLINE_EVERY)
    }
}
