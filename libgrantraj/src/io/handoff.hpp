// Hand-off of a piped document between two grantraj processes (docs/file-format.md,
// "Pipes"). A document streamed through a pipe is written twice more (into the pipe,
// into the reader's spool); between two grantraj tools it is instead renamed into the
// reader's spool and only a one-line record goes through the pipe:
//   1. the reader, before it reads stdin, names its spool in a marker file
//      $TMPDIR/grantraj-pipe-INODE (INODE: the pipe's);
//   2. the writer, at commit, finds the marker of the process that holds the read end of
//      its stdout (checked through /proc/PID/fd/0, so a stale marker is never trusted),
//      renames its spool onto the reader's (copies it across filesystems), then writes
//      the record "\x89GRANTRAJ-HANDOFF BYTES\n" instead of the document;
//   3. the reader takes the record, or, from any other writer, the document's bytes.
// Either side without the other streams the bytes as before. GRANTRAJ_HANDOFF=0 in the
// environment turns the hand-off off (both sides).
#pragma once
#include <cstddef>
#include <optional>
#include <string>

namespace grantraj::io::handoff {

//! False when GRANTRAJ_HANDOFF=0.
bool enabled();

//! The reader's marker for the pipe on fd 0, naming `spool`; removed by withdraw() or
//! on destruction. Best effort: without a writable $TMPDIR there is no marker.
class Announcement {
 public:
  explicit Announcement(const std::string& spool);
  ~Announcement() { withdraw(); }
  Announcement(const Announcement&) = delete;
  Announcement& operator=(const Announcement&) = delete;
  void withdraw();

 private:
  std::string marker_;
};

//! Reads the first bytes of stdin. A hand-off record gives the document's size (the
//! document is then in the announced spool); otherwise nullopt, and `head` holds the
//! bytes read, which belong to the document.
std::optional<size_t> read_record(std::string& head);

//! The spool a grantraj reader on the other end of stdout has announced, or "".
std::string reader_spool();

//! Moves the closed document `from` onto `to` (rename; a copy across filesystems).
void move_document(const std::string& from, const std::string& to);

//! Tells the reader that its spool holds the document of `bytes` bytes.
void send_record(size_t bytes);

}  // namespace grantraj::io::handoff
