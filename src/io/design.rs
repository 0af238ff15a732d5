//! The convergence history of a design (`history.csv`): one row per inner
//! solve, in the order the search made them.

use super::table::{Cell, Table};
use crate::analysis::design::{DesignSpace, HistoryRow, Stage};

/// The history table: `solve,stage,<variables...>,value,best,status`,
/// with `comments` first (the objective and its unit). An absent value is
/// the empty field.
pub fn history_csv(space: &DesignSpace, rows: &[HistoryRow], comments: &[String]) -> String {
    let mut header = vec!["solve".to_string(), "stage".to_string()];
    header.extend(space.variables().iter().map(|(v, _)| v.name().to_string()));
    header.extend(["value", "best", "status"].map(String::from));
    let mut t = Table::new(comments, &header);
    for r in rows {
        let stage = match r.stage {
            Stage::Seed => "seed".to_string(),
            Stage::Polish(n) => format!("polish {n}"),
        };
        let mut cells = vec![Cell::from(r.solve), Cell::Text(&stage)];
        cells.extend(r.x.iter().map(|&v| Cell::Num(v)));
        cells.extend([r.value.into(), r.best.into(), Cell::Text(&r.status)]);
        t.row(&cells);
    }
    t.finish()
}
