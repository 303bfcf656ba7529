//! sightline: scene files, plans and jobs (placeholder).
