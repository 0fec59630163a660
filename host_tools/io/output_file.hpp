// io/output_file.hpp — an output file that replaces its destination only when
// it is complete, so no command loses a file it has not finished reading or
// leaves half an output behind.
//
// open(path, what) creates a temporary file beside the destination (the same
// directory after symbolic links are followed, named ".NAME.XXXXXX", with the
// destination's mode, or 0666 less the umask for a new file), so an unwritable
// directory fails before any work. Everything written goes there. commit()
// flushes it and renames it over the destination in one step; an OutputFile
// destroyed without commit() (an error, an exception) removes its temporary
// file and leaves the destination as it was.
//
// Where a rename would change what the destination is, commit() copies the
// complete output into the existing file instead (its inode, links, owner and
// mode kept): a file of several hard links, someone else's file, an existing
// file in a directory we may not write (the temporary then lives in TMPDIR),
// and a rename the directory refuses (a sticky /tmp). The copy is not atomic:
// if it fails, the error says so and names the temporary file, which is kept
// and holds the complete output.
//
// Written directly, as a stream, appending: a destination that exists and is
// not a regular file (a device such as /dev/null, a FIFO), a name of an open
// descriptor (/dev/stdout, /dev/stderr, /dev/fd/N, /proc/PID/fd/N: when the
// shell redirects stdout to a file, /dev/stdout is that file, and reopening it
// with O_TRUNC cut what the shell had appended), and a dangling symbolic link
// (its target is created). A link to an existing file has that file replaced.
//
// Errors: std::runtime_error "PATH: cannot open for writing the WHAT: REASON",
// "PATH: cannot replace it with the WHAT: REASON" and "PATH: error while
// writing the WHAT[: REASON]". Host code; not thread-safe (the umask is read
// once, by setting it).
//
// Durability: commit() fsyncs the complete output before the rename (or after
// the copy), then its directory (best effort), so a power cut leaves the old
// file or the new one, not an empty one.
//
// Signals: the first open() that makes a temporary file installs a handler
// for SIGINT, SIGTERM and SIGHUP, on those that still have their default
// action, which removes every open temporary and dies of the signal as it
// would have. The three are held back while a temporary is created and
// registered, and while commit() copies into a destination (a stop then
// waits for the copy to end), so none finds a temporary it does not know of
// or leaves a destination cut short. A command with its own handler keeps it
// (and must commit or destroy its outputs itself); an ignored signal stays
// ignored. Other deaths (SIGKILL, SIGQUIT, SIGPIPE, SIGALRM, a crash), or more
// than 16 outputs open at once, can still leave a ".NAME.XXXXXX" behind.
#pragma once
#include <fstream>
#include <ostream>
#include <string>

namespace slicegrasp {
namespace hostio {

class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  /// Opens `path` (not "" and not "-": the caller handles none and stdout).
  /// `what` names the output in messages, e.g. "JSON output".
  void open(const std::string& path, const char* what);
  bool is_open() const { return open_; }
  /// The stream to write; only while is_open().
  std::ostream& stream() { return file_; }
  /// Flushes, closes and moves the output into place; the object is then
  /// closed. Throws std::runtime_error on a write or rename failure (the
  /// destination then keeps its old content; after a failed copy, see above).
  void commit();

 private:
  void discard();
  void release_slot();

  std::string path_;  // as the user named it, for messages
  std::string dest_;  // where the rename goes (symbolic links followed)
  std::string temp_;  // "" when writing the destination directly
  std::string what_;
  bool copy_ = false;  // commit() copies into the destination instead of renaming
  std::ofstream file_;
  bool open_ = false;
  int slot_ = -1;  // the signal handler's slot for temp_, -1 if none
};

}  // namespace hostio
}  // namespace slicegrasp
