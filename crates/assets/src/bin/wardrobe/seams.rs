//! Where a layer's panels are sewn together, derived from the panel cuts: a vertical seam
//! where one panel's last column is another's first (side seams at θ = ±90°, centre back
//! at 180°, princess seams elsewhere), a horizontal seam where one panel's last row is
//! another's first (waist and waistband seams). Stored in the glTF as named seams; the
//! geometry of a seam is the set of welded edges two UV charts share.

use crate::panels::PanelCut;

#[derive(Clone, Debug)]
pub struct Seam {
    pub name: String,
    pub panels: [String; 2],
}

fn column_name(column: usize, columns: usize) -> String {
    let c = column % columns;
    if c == 0 {
        "centre front seam".into()
    } else if c * 4 == columns {
        "left side seam".into()
    } else if c * 2 == columns {
        "centre back seam".into()
    } else if c * 4 == 3 * columns {
        "right side seam".into()
    } else if c < columns / 2 {
        "left princess seam".into()
    } else {
        "right princess seam".into()
    }
}

fn overlap(a: (usize, usize), b: (usize, usize)) -> bool {
    a.0 < b.1 && b.0 < a.1
}

fn columns_overlap(a: &PanelCut, b: &PanelCut, n: usize) -> bool {
    (a.first_column..a.last_column).any(|c| (b.first_column..b.last_column).any(|d| c % n == d % n))
}

pub fn derive(cuts: &[PanelCut], columns: usize, row_seam_name: &dyn Fn(usize) -> String) -> Vec<Seam> {
    let mut seams = Vec::new();
    for (i, a) in cuts.iter().enumerate() {
        for (k, b) in cuts.iter().enumerate() {
            if i == k {
                continue;
            }
            if a.last_column % columns == b.first_column % columns && overlap((a.first_row, a.last_row), (b.first_row, b.last_row)) {
                seams.push(Seam { name: column_name(a.last_column, columns), panels: [a.name.clone(), b.name.clone()] });
            }
            if a.last_row == b.first_row && columns_overlap(a, b, columns) {
                seams.push(Seam { name: row_seam_name(a.last_row), panels: [a.name.clone(), b.name.clone()] });
            }
        }
    }
    seams
}
