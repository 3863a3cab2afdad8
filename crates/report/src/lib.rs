//! Writers and readable reports (CSV, .sto, figures, HTML) from results.
