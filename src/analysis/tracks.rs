//! The edges of a stable region as curves: the stable intervals of neighbouring boundary
//! columns ([`crate::map::BoundaryColumn`]) joined into tracks, one track per pair of edges
//! (its lower ends and its upper ends). The one rule by which the figures and the page draw the
//! region's edges, on the maps and in the long-chains views.

use crate::map::BoundaryColumn;

/// One point of a track: a column's `b` and the stable interval `[lo, hi]` it holds there.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TrackPoint {
    /// The column's aspect ratio.
    pub b: f64,
    /// The interval's lower end.
    pub lo: f64,
    /// The interval's upper end.
    pub hi: f64,
}

/// Overlapping stable intervals of the consecutive columns `start ..= end`, one point a column.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Track {
    /// The first column.
    pub start: usize,
    /// The last column.
    pub end: usize,
    /// The track's interval in each of its columns.
    pub points: Vec<TrackPoint>,
}

/// Groups the stable intervals of consecutive columns into tracks: an interval continues the
/// first track of the previous column, not yet continued, whose interval overlaps it
/// (`lo <= hi'` and `hi >= lo'`); otherwise it starts a track. A region that splits, merges,
/// opens or closes between two columns thus ends its tracks there, and each track is drawn as
/// two curves (its `lo` and its `hi`).
pub fn tracks(columns: &[BoundaryColumn]) -> Vec<Track> {
    let mut tracks: Vec<Track> = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for (i, col) in columns.iter().enumerate() {
        let mut next = Vec::new();
        for &[lo, hi] in &col.intervals {
            let point = TrackPoint { b: col.b, lo, hi };
            let continued = active.iter().copied().find(|&t| {
                let last = tracks[t].points[tracks[t].points.len() - 1];
                !next.contains(&t) && lo <= last.hi && hi >= last.lo
            });
            match continued {
                Some(t) => {
                    tracks[t].points.push(point);
                    tracks[t].end = i;
                    next.push(t);
                }
                None => {
                    tracks.push(Track {
                        start: i,
                        end: i,
                        points: vec![point],
                    });
                    next.push(tracks.len() - 1);
                }
            }
        }
        active = next;
    }
    tracks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn col(b: f64, intervals: &[[f64; 2]]) -> BoundaryColumn {
        BoundaryColumn {
            b,
            intervals: intervals.to_vec(),
        }
    }

    #[test]
    fn overlapping_intervals_join_and_a_split_starts_a_track() {
        let cols = [
            col(0.1, &[[0.2, 0.5]]),
            col(0.2, &[[0.25, 0.55]]),
            // The region splits: the lower part continues the track, the upper one is new.
            col(0.3, &[[0.3, 0.35], [0.45, 0.6]]),
            // A gap: nothing continues.
            col(0.4, &[]),
            col(0.5, &[[0.3, 0.4]]),
        ];
        let t = tracks(&cols);
        assert_eq!(t.len(), 3);
        assert_eq!((t[0].start, t[0].end, t[0].points.len()), (0, 2, 3));
        assert_eq!(
            t[0].points[2],
            TrackPoint {
                b: 0.3,
                lo: 0.3,
                hi: 0.35
            }
        );
        assert_eq!((t[1].start, t[1].end), (2, 2));
        assert_eq!((t[2].start, t[2].end), (4, 4));
    }
}
