//! The regions of a diagram as polygons, not cells: each column (a value of the x axis) is
//! cut into pieces of one class along y, the edges where the class changes located finely
//! (at a bracketed line where one lies there); neighbouring columns are joined piece to
//! piece by straight edges, as the lines through them are. A class present in one column
//! and not the next narrows to a point at the place it would take there.

use crate::output::plot::{Series, Style};

/// A line over the columns (x, its y where the column has it), drawn only between
/// neighbouring columns that both have it: one series per run of consecutive columns, the
/// legend entry on the first, so that a line never bridges columns where it is absent (a
/// transition not found there is not one between its neighbours' values).
pub fn column_line(
    label: &str,
    color: usize,
    columns: impl IntoIterator<Item = (f64, Option<f64>)>,
) -> Vec<Series> {
    let columns: Vec<(f64, Option<f64>)> = columns.into_iter().collect();
    columns
        .split(|(_, y)| y.is_none())
        .filter(|run| !run.is_empty())
        .enumerate()
        .map(|(k, run)| {
            let l = if k == 0 { label } else { "" };
            let points = run.iter().filter_map(|&(x, y)| Some((x, y?))).collect();
            Series::new(Style::LineMarkers, l, points).with_color(color)
        })
        .collect()
}

/// A stretch `lo … hi` of a column in one class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece<C> {
    pub class: C,
    pub lo: f64,
    pub hi: f64,
}

/// A column of a diagram: its x and its pieces, in increasing y.
#[derive(Clone, Debug)]
pub struct Column<C> {
    pub x: f64,
    pub pieces: Vec<Piece<C>>,
}

/// Bisections that place an edge between two samples without a line there (2⁻²⁰ of the
/// sample spacing: below any drawn width).
const EDGE_BISECTIONS: usize = 20;

impl<C: Copy + PartialEq> Column<C> {
    /// The column at `x` whose class at y is `class(y)`, sampled at `ys` (increasing); an edge
    /// between two samples is where `class` changes (by bisection), moved onto the nearest
    /// of `lines` (bracketed transitions) between the two samples if one lies there.
    pub fn sampled(x: f64, ys: &[f64], class: impl Fn(f64) -> C, lines: &[f64]) -> Self {
        let mut pieces: Vec<Piece<C>> = Vec::new();
        for (k, &y) in ys.iter().enumerate() {
            let c = class(y);
            match pieces.last_mut() {
                Some(p) if p.class == c => p.hi = y,
                Some(p) => {
                    let lo = ys[k - 1];
                    let change = bisect(lo, y, &class);
                    let edge = lines
                        .iter()
                        .copied()
                        .filter(|l| (lo..=y).contains(l))
                        .min_by(|a, b| (a - change).abs().total_cmp(&(b - change).abs()))
                        .unwrap_or(change);
                    p.hi = edge;
                    pieces.push(Piece {
                        class: c,
                        lo: edge,
                        hi: y,
                    });
                }
                None => pieces.push(Piece {
                    class: c,
                    lo: y,
                    hi: y,
                }),
            }
        }
        Self { x, pieces }
    }
}

/// Where the class changes between `lo` and `hi`.
fn bisect<C: PartialEq>(mut lo: f64, mut hi: f64, class: impl Fn(f64) -> C) -> f64 {
    let below = class(lo);
    for _ in 0..EDGE_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if class(mid) == below {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The pieces of two columns paired in order: the longest common run of classes matched,
/// every other piece paired with a piece of no height where it would lie in the other.
fn aligned<C: Copy + PartialEq>(a: &[Piece<C>], b: &[Piece<C>]) -> Vec<(Piece<C>, Piece<C>)> {
    let (n, m) = (a.len(), b.len());
    // common[i][j]: the longest common run of classes of a[i..] and b[j..].
    let mut common = vec![vec![0usize; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            common[i][j] = if a[i].class == b[j].class {
                common[i + 1][j + 1] + 1
            } else {
                common[i + 1][j].max(common[i][j + 1])
            };
        }
    }
    let flat = |p: &[Piece<C>], k: usize, class: C| {
        let at = if k == 0 { p[0].lo } else { p[k - 1].hi };
        Piece {
            class,
            lo: at,
            hi: at,
        }
    };
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < n || j < m {
        if i < n && j < m && a[i].class == b[j].class {
            out.push((a[i], b[j]));
            (i, j) = (i + 1, j + 1);
        } else if i < n && (j == m || common[i + 1][j] >= common[i][j + 1]) {
            out.push((a[i], flat(b, j, a[i].class)));
            i += 1;
        } else {
            out.push((flat(a, i, b[j].class), b[j]));
            j += 1;
        }
    }
    out
}

/// The polygons of every class between neighbouring columns (in increasing x), clipped to
/// `y_range`: one quadrilateral (or triangle) per pair of pieces.
pub fn polygons<C: Copy + PartialEq>(
    columns: &[Column<C>],
    y_range: (f64, f64),
) -> Vec<(C, Vec<(f64, f64)>)> {
    let mut out = Vec::new();
    for w in columns.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.pieces.is_empty() || b.pieces.is_empty() {
            continue;
        }
        let pairs = aligned(&a.pieces, &b.pieces);
        let quads: Vec<(C, Vec<(f64, f64)>)> = match pairs.iter().all(overlapping) {
            true => pairs
                .iter()
                .map(|(p, q)| {
                    (
                        p.class,
                        vec![(a.x, p.lo), (b.x, q.lo), (b.x, q.hi), (a.x, p.hi)],
                    )
                })
                .collect(),
            false => halfway(a, b),
        };
        for (c, quad) in quads {
            let clipped = clip_y(&quad, y_range);
            if clipped.len() >= 3 {
                out.push((c, clipped));
            }
        }
    }
    out
}

/// Whether two paired pieces overlap in y (a piece of no height pairs with anything).
fn overlapping<C>((p, q): &(Piece<C>, Piece<C>)) -> bool {
    p.lo == p.hi || q.lo == q.hi || (p.lo <= q.hi && q.lo <= p.hi)
}

/// Each column's pieces as rectangles out to halfway between the two.
fn halfway<C: Copy>(a: &Column<C>, b: &Column<C>) -> Vec<(C, Vec<(f64, f64)>)> {
    let mid = 0.5 * (a.x + b.x);
    let rect = |x0: f64, x1: f64, p: &Piece<C>| {
        (
            p.class,
            vec![(x0, p.lo), (x1, p.lo), (x1, p.hi), (x0, p.hi)],
        )
    };
    let left = a.pieces.iter().map(|p| rect(a.x, mid, p));
    left.chain(b.pieces.iter().map(|p| rect(mid, b.x, p)))
        .collect()
}

/// `poly` clipped to lo ≤ y ≤ hi (Sutherland–Hodgman against the two lines).
pub fn clip_y(poly: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    let below = clip(poly, |p| p.1 - lo);
    clip(&below, |p| hi - p.1)
}

/// `poly` where `inside(p) ≥ 0`, `inside` affine.
fn clip(poly: &[(f64, f64)], inside: impl Fn((f64, f64)) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (k, &p) in poly.iter().enumerate() {
        let q = poly[(k + 1) % poly.len()];
        let (fp, fq) = (inside(p), inside(q));
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line absent from columns between two of its values is drawn as two runs (the
    /// legend entry once), not across the gap; a run of one column is a marker.
    #[test]
    fn a_column_line_breaks_where_a_column_lacks_it() {
        let cols = [
            (1.0, Some(2.0)),
            (1.5, Some(2.1)),
            (2.0, None),
            (2.5, None),
            (3.0, Some(3.5)),
        ];
        let s = column_line("ends", 3, cols);
        let points: Vec<_> = s.iter().map(|s| s.points.clone()).collect();
        assert_eq!(points, vec![vec![(1.0, 2.0), (1.5, 2.1)], vec![(3.0, 3.5)]]);
        let labels: Vec<_> = s.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["ends", ""]);
        assert!(s.iter().all(|s| s.color == Some(3)));
        assert!(column_line("none", 0, [(1.0, None)]).is_empty());
    }

    fn piece(class: u8, lo: f64, hi: f64) -> Piece<u8> {
        Piece { class, lo, hi }
    }

    #[test]
    fn a_column_places_its_edges_at_the_lines_or_where_the_class_changes() {
        let ys: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let class = |y: f64| u8::from(y >= 3.3) + u8::from(y >= 7.0);
        let c = Column::sampled(0.0, &ys, class, &[3.25, 8.5]);
        let edges: Vec<(u8, f64, f64)> = c.pieces.iter().map(|p| (p.class, p.lo, p.hi)).collect();
        assert_eq!(edges[0], (0, 0.0, 3.25));
        assert_eq!(edges[1].0, 1);
        assert!(
            (edges[1].2 - 7.0).abs() < 1e-5,
            "bisected edge {:?}",
            edges[1]
        );
        assert_eq!(edges[2].2, 10.0);
    }

    #[test]
    fn a_class_missing_next_door_narrows_to_a_point_and_the_area_is_kept() {
        let a = Column {
            x: 0.0,
            pieces: vec![piece(0, 0.0, 2.0), piece(1, 2.0, 5.0), piece(2, 5.0, 10.0)],
        };
        let b = Column {
            x: 1.0,
            pieces: vec![piece(0, 0.0, 2.0), piece(2, 2.0, 10.0)],
        };
        let polys = polygons(&[a, b], (0.0, 10.0));
        assert_eq!(polys.len(), 3);
        let area = |p: &[(f64, f64)]| {
            let n = p.len();
            0.5 * (0..n)
                .map(|k| p[k].0 * p[(k + 1) % n].1 - p[(k + 1) % n].0 * p[k].1)
                .sum::<f64>()
                .abs()
        };
        // The middle class is a triangle of width 1 and height 3 at x = 0.
        assert!((area(&polys[1].1) - 1.5).abs() < 1e-12);
        let total: f64 = polys.iter().map(|(_, p)| area(p)).sum();
        assert!(
            (total - 10.0).abs() < 1e-12,
            "the tiling covers the strip: {total}"
        );
    }

    #[test]
    fn rearranged_classes_meet_halfway_instead_of_crossing() {
        let a = Column {
            x: 0.0,
            pieces: vec![piece(0, 0.0, 9.0), piece(1, 9.0, 10.0)],
        };
        let b = Column {
            x: 1.0,
            pieces: vec![piece(1, 0.0, 1.0), piece(0, 1.0, 10.0)],
        };
        let polys = polygons(&[a, b], (0.0, 10.0));
        let xs: Vec<f64> = polys
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.0))
            .collect();
        assert!(xs.contains(&0.5), "split halfway: {polys:?}");
        assert_eq!(polys.len(), 4);
    }

    #[test]
    fn clipping_keeps_the_part_inside() {
        let sq = [(0.0, 0.0), (1.0, 0.0), (1.0, 4.0), (0.0, 4.0)];
        let c = clip_y(&sq, (1.0, 2.0));
        let ys: Vec<f64> = c.iter().map(|p| p.1).collect();
        assert!(ys.iter().all(|&y| (1.0..=2.0).contains(&y)) && c.len() == 4);
    }
}
