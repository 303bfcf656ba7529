//! The page's files, embedded in the binary: the only files the server serves. Request paths
//! are looked up in this fixed table and never reach the file system.

/// One embedded file.
pub struct Asset {
    /// Its path on the server.
    pub path: &'static str,
    /// Its content type.
    pub mime: &'static str,
    /// Its bytes.
    pub body: &'static [u8],
}

/// Every embedded file.
pub const ASSETS: &[Asset] = &[
    Asset {
        path: "/",
        mime: "text/html; charset=utf-8",
        body: include_bytes!("../../assets/view/index.html"),
    },
    Asset {
        path: "/viewer.js",
        mime: "text/javascript; charset=utf-8",
        body: include_bytes!("../../assets/view/viewer.js"),
    },
    Asset {
        path: "/viewer.css",
        mime: "text/css; charset=utf-8",
        body: include_bytes!("../../assets/view/viewer.css"),
    },
];

/// The asset at `path`, if any (`/index.html` is `/`).
pub fn find(path: &str) -> Option<&'static Asset> {
    let path = if path == "/index.html" { "/" } else { path };
    ASSETS.iter().find(|a| a.path == path)
}
