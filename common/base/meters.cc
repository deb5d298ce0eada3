#include "common/base/meters.h"

#include <cmath>

#include "common/base/check.h"

namespace ssc {
namespace {

// "a.b" lies in group "a"; a group and a leaf of the same name would need one JSON key to be
// both a number and an object.
bool InGroup(std::string_view name, std::string_view group) {
  return name.size() > group.size() && name.starts_with(group) && name[group.size()] == '.';
}

}  // namespace

Meters::Entry& Meters::Find(std::string_view name) {
  if (auto it = index_.find(name); it != index_.end()) return entries_[it->second];
  SSC_CHECK_MSG(!name.empty() && name.front() != '.' && name.back() != '.' && name.find("..") == std::string_view::npos,
                "meter name '" + std::string(name) + "' has an empty part");
  for (const Entry& e : entries_) {
    SSC_CHECK_MSG(!InGroup(e.name, name) && !InGroup(name, e.name),
                  "meter '" + std::string(name) + "' and '" + e.name + "' would share a JSON key");
  }
  index_.emplace(std::string(name), entries_.size());
  entries_.push_back(Entry{std::string(name), Show::kMean, MinMeanMax()});
  return entries_.back();
}

void Meters::Declare(std::string_view name, Show show) { Find(name).show = show; }

const MinMeanMax& Meters::Get(std::string_view name) const {
  static const MinMeanMax kEmpty;
  auto it = index_.find(name);
  return it == index_.end() ? kEmpty : entries_[it->second].meter;
}

void Meters::Reset() {
  for (Entry& e : entries_) e.meter.Reset();
}

void Meters::AddGroup(std::string_view prefix, JsonObject& out) const {
  std::vector<std::string_view> done;  // this level's keys already written
  for (const Entry& e : entries_) {
    const std::string_view name = e.name;
    if (!name.starts_with(prefix)) continue;
    const std::string_view rest = name.substr(prefix.size());
    const std::string_view key = rest.substr(0, rest.find('.'));
    if (std::find(done.begin(), done.end(), key) != done.end()) continue;
    done.push_back(key);
    if (key.size() < rest.size()) {  // a group: every entry under prefix + key + "."
      JsonObject group;
      AddGroup(name.substr(0, prefix.size() + key.size() + 1), group);
      out.Add(key, group);
    } else if (e.show == Show::kMinMeanMax) {
      out.Add(key, e.meter.Json());
    } else if (e.meter.count() > 0) {
      out.Add(key, e.meter.mean());
    } else {
      out.Add(key, empty_ == Empty::kZero ? 0.0 : std::nan(""));
    }
  }
}

JsonObject Meters::Json() const {
  JsonObject o;
  AddGroup("", o);
  return o;
}

void Meters::AddTo(JsonObject& record) const { AddGroup("", record); }

}  // namespace ssc
