// Small status-propagation macros (Debian's Abseil 20220623 ships none).
// Thread-safe: they are expressions over local values only.
#ifndef DPNAV_CORE_PLANNING_STATUS_MACROS_H_
#define DPNAV_CORE_PLANNING_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define DPNAV_CONCAT_INNER_(a, b) a##b
#define DPNAV_CONCAT_(a, b) DPNAV_CONCAT_INNER_(a, b)

// Returns from the enclosing function when `expr` (an absl::Status) is not OK.
#define DPNAV_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::absl::Status dpnav_status_ = (expr);         \
    if (!dpnav_status_.ok()) return dpnav_status_; \
  } while (0)

// `DPNAV_ASSIGN_OR_RETURN(auto x, MakeX());` binds the value of an
// absl::StatusOr or returns its status.
#define DPNAV_ASSIGN_OR_RETURN(lhs, expr) \
  DPNAV_ASSIGN_OR_RETURN_IMPL_(DPNAV_CONCAT_(dpnav_statusor_, __LINE__), lhs, expr)
#define DPNAV_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return tmp.status();                \
  lhs = std::move(tmp).value()

#endif  // DPNAV_CORE_PLANNING_STATUS_MACROS_H_
