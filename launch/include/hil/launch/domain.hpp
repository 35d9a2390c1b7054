// DDS domains shared by every user of the machine, and the Fast DDS shared-memory files that
// runs killed with SIGKILL leave in /dev/shm.
#pragma once

#include <cstdint>
#include <string>

namespace hil::launch {

// A DDS domain id no other run on this machine is using, by any user: claimed with a lock
// file in /tmp/hil-dds-domains (mode 1777, lock files 0666; $HIL_DOMAIN_LOCK_DIR overrides)
// held until the returned fd is closed, and with no Fast DDS port of that domain left in
// /dev/shm (stale ones are removed). -1 when none is free, with the reason (paths, errors).
int claim_domain(std::uint32_t& domain, std::string& error);

// Removes the Fast DDS shared-memory files in /dev/shm that processes killed without closing
// (SIGKILL) left behind, as `fastdds shm clean` does: segments whose lock nobody holds, and
// ports whose locks nobody holds, of domains no hil run has claimed; and data-sharing pools.
// A file some process has open or mapped (/proc/PID/fd and maps: a participant setting it up,
// a reader) stays, and so do other users' files (sticky /dev/shm). Returns the number of
// files removed.
int clean_stale_shm();

// Removes the stale Fast DDS ports of `domain`, one this process has claimed (its claim keeps
// clean_stale_shm away from them). Returns the number of files removed.
int clean_domain_ports(std::uint32_t domain);

}  // namespace hil::launch
