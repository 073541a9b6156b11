// Keeps a library target valid while its module has no source yet.
