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

/// Groups the stable intervals of consecutive columns into tracks. An interval continues the
/// first track of the previous column, not yet continued, whose interval overlaps it
/// (`lo <= hi'` and `hi >= lo'`). The intervals left over then continue the tracks left over,
/// in order, when there are as many of each: a narrow window whose edges move by more than its
/// width from one column to the next (near the tip of a region, where both edges bend the same
/// way) overlaps nothing of its neighbour, yet it is the same window. Any other interval starts a
/// track. A region that splits, merges, opens or closes between two columns thus ends its
/// tracks there, and each track is drawn as two curves (its `lo` and its `hi`).
pub fn tracks(columns: &[BoundaryColumn]) -> Vec<Track> {
    let mut tracks: Vec<Track> = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for (i, col) in columns.iter().enumerate() {
        let mut assigned: Vec<Option<usize>> = Vec::with_capacity(col.intervals.len());
        for &[lo, hi] in &col.intervals {
            let continued = active.iter().copied().find(|&t| {
                let last = tracks[t].points[tracks[t].points.len() - 1];
                !assigned.contains(&Some(t)) && lo <= last.hi && hi >= last.lo
            });
            assigned.push(continued);
        }
        let free: Vec<usize> = active
            .iter()
            .copied()
            .filter(|t| !assigned.contains(&Some(*t)))
            .collect();
        if free.len() == assigned.iter().filter(|a| a.is_none()).count() {
            let mut free = free.into_iter();
            for a in assigned.iter_mut().filter(|a| a.is_none()) {
                *a = free.next();
            }
        }
        let mut next = Vec::with_capacity(assigned.len());
        for (&[lo, hi], a) in col.intervals.iter().zip(assigned) {
            let point = TrackPoint { b: col.b, lo, hi };
            match a {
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

    #[test]
    fn a_narrow_window_that_moves_by_more_than_its_width_stays_one_track() {
        // Near a region's tip both edges fall faster than the window is wide: no two
        // neighbouring intervals overlap, but each column holds the one window.
        let cols = [
            col(0.72, &[[0.4728, 0.48]]),
            col(0.74, &[[0.4443, 0.4524]]),
            col(0.76, &[[0.4175, 0.4224]]),
            col(0.78, &[[0.3891, 0.3916]]),
        ];
        let t = tracks(&cols);
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].start, t[0].end, t[0].points.len()), (0, 3, 4));
        // Two windows that both move clear of their neighbours keep their order.
        let cols = [
            col(0.1, &[[0.1, 0.11], [0.5, 0.51]]),
            col(0.2, &[[0.2, 0.21], [0.6, 0.61]]),
        ];
        let t = tracks(&cols);
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].points[1].lo, 0.2);
        assert_eq!(t[1].points[1].lo, 0.6);
        // One window that overlaps and one that does not, beside a track that ended: the
        // overlapping one continues its track and the other the track left over.
        let cols = [
            col(0.1, &[[0.1, 0.3], [0.5, 0.51]]),
            col(0.2, &[[0.2, 0.4], [0.6, 0.61]]),
        ];
        let t = tracks(&cols);
        assert_eq!(t.len(), 2);
        assert_eq!(t[1].points.len(), 2);
    }
}
