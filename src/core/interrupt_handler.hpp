// The interrupt handling of afada's child processes and scratch folders: on SIGINT,
// SIGTERM or SIGHUP every registered child's process group is stopped and every
// registered folder removed, with async-signal-safe calls only, before afada ends
// with the signal. Internal to src/core/child_process.cpp.
#pragma once

#include <sys/types.h>

#include <string>

namespace afada::interrupts {

// Slots for live children (their process groups); beyond the table's size a child
// is not stopped on an interrupt.
void register_child(pid_t pid);
void unregister_child(pid_t pid);
// A folder to remove on an interrupt; returns its slot, or -1 when the table is full.
int register_folder(const std::string& path);
void unregister_folder(int slot);
// Whether an interrupt has come (the handler is running or has run).
bool interrupted();
// Installs the handler once, for each signal that still has its default action.
void install_interrupt_handler();
// A thread that sees a child end, or starts one, while the handler runs leaves the
// rest to the handler (which ends afada) instead of carrying on with a half-stopped
// run.
void park_if_interrupted();

}  // namespace afada::interrupts
