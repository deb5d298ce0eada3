// Move-only RAII owners for Cyclone DDS handles and QoS objects, and the translation of DDS
// return codes into ssc::Status. Owners are declared in creation order wherever they are
// members, so destruction (reverse order) deletes children before their parents.
#pragma once

#include <dds/dds.h>

#include <string>
#include <string_view>
#include <utility>

#include "common/base/status.h"

namespace ssc::dds {

// "creating reader 'ssc_trajectory': Bad parameter" (dds_strretcode of rc).
inline Status DdsError(dds_return_t rc, std::string_view what) {
  return Unavailable(std::string(what) + ": " + dds_strretcode(rc));
}
inline Status CheckRc(dds_return_t rc, std::string_view what) {
  return rc < 0 ? DdsError(rc, what) : Status::Ok();
}

// Owns one dds_entity_t (participant, topic, reader, writer, condition, waitset...).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  // Wraps the result of a dds_create_* call: a negative value is an error code.
  static Result<Entity> Adopt(dds_entity_t handle_or_rc, std::string_view what) {
    if (handle_or_rc < 0) return DdsError(handle_or_rc, what);
    return Entity(handle_or_rc);
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      Reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }
  ~Entity() { Reset(); }

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  // Deleting an entity whose parent is already gone returns an error: harmless, ignored.
  void Reset() {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }
  // Forgets the handle without deleting it (it was deleted with its parent).
  void Release() { handle_ = 0; }

 private:
  dds_entity_t handle_ = 0;
};

// Owns one dds_qos_t; created, filled, used and deleted straight away (qos_profiles.h).
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  Qos(Qos&& o) noexcept : qos_(std::exchange(o.qos_, nullptr)) {}
  Qos& operator=(Qos&& o) noexcept {
    if (this != &o) {
      if (qos_) dds_delete_qos(qos_);
      qos_ = std::exchange(o.qos_, nullptr);
    }
    return *this;
  }
  ~Qos() {
    if (qos_) dds_delete_qos(qos_);
  }
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

}  // namespace ssc::dds
