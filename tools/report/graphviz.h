// Graphviz layout for the report's Markov graph: runs `dot -Tsvg` (the Debian package
// graphviz) as a child process on a temporary file and returns the SVG element it drew.
#pragma once

#include <string>

#include "t3dv/status.h"

namespace t3dv::report {

/// Lays out `dot_source` (a Graphviz graph) with `dot -Tsvg`, found on PATH, and returns the
/// `<svg ...>...</svg>` element of its output (XML prolog, doctype and comments before it
/// removed) so that it can be inlined in HTML. Temporary files are removed in every case.
/// Errors: kNotFound when `dot` is not on PATH (the message says to install graphviz);
/// kInternal when dot exits with a non-zero status or a signal (its stderr is quoted) or
/// writes no SVG; kIoError for temporary-file failures.
Result<std::string> render_dot_svg(const std::string& dot_source);

}  // namespace t3dv::report
