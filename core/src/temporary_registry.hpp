// SPDX-License-Identifier: MIT
#pragma once
// The temporaries of live AtomicFiles, removed when SIGINT, SIGTERM, SIGHUP or SIGQUIT
// ends the process (private to core/).
//
// READ ME FIRST: the first registration installs a handler for each of those
// signals whose disposition is still the default (a command that handles them
// itself, to stop and finish its outputs, keeps its own handler, and then the
// destructors remove the temporaries). The handler is async-signal-safe: it
// only unlink()s the registered paths (fixed slots, no allocation), then the
// default action runs again (SA_RESETHAND) with the signal re-raised, so the
// process still ends by the signal. At most 32 paths of under 1 KiB are
// tracked at once; a temporary beyond that is not removed on a signal.
namespace signts::core::detail {

/// Registers `path` (copied); false when every slot is taken or it is too long.
/// A directory is removed (rmdir) after every file, so it should be empty by then.
bool register_temporary(const char* path, bool directory = false);
/// Forgets `path` (after the temporary was renamed or removed); unknown paths are ignored.
void unregister_temporary(const char* path);

}  // namespace signts::core::detail
