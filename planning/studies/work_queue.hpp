#pragma once
// The dynamic queue behind distributed and parallel studies (sweep cases, compare runs): tasks
// 0..count-1 handed out in order to `slots` workers, each taking the next task as soon as it is
// free. With MPI, slot r > 0 stands for rank r (its thread hands the task over and waits for the
// answer) and slot 0 is this process; with threads (-j), every slot is a thread of this process.
#include <cstddef>
#include <functional>

namespace flexplan {

/// Does task `task` on worker `slot` (0 <= slot < slots).
using WorkQueueTask = std::function<void(int slot, std::size_t task)>;

/// Runs tasks 0..count-1 on min(count, slots) workers (one: in the calling thread, else one
/// thread each), a free worker taking the lowest task not yet taken. `stop` (may be empty) is
/// polled, under the queue's lock, before every take: once it returns true no further task
/// starts. The first exception a task throws also ends the taking; the running tasks finish and
/// it is rethrown here. Returns true when tasks were left untaken because `stop` said so.
bool runWorkQueue(std::size_t count, int slots, const std::function<bool()>& stop,
                  const WorkQueueTask& task);

}  // namespace flexplan
