// Files a tool creates under a name it means to remove or rename (named spools, the
// hand-off marker, outputs before their rename). Destructors remove them on every
// error path; remove_on_signal() (called by the tools, not by the library) also
// removes them when SIGINT, SIGTERM, SIGHUP or SIGPIPE ends the process.
#pragma once
#include <string>

namespace grantraj::io::temp_names {

void add(const std::string& path);
void remove(const std::string& path);  //!< forgets `path` (the caller removed or renamed it)
void remove_on_signal();

}  // namespace grantraj::io::temp_names
