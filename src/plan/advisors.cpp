// The scripted and automatic advisors (the escape through OMPL is in escape.cpp).
#include "manikin/advisor.hpp"

#include <algorithm>

namespace manikin {

Intervention ScriptedAdvisor::advise(const StallContext& stall) { return advise_all(stall).front(); }

std::vector<Intervention> ScriptedAdvisor::advise_all(const StallContext& stall) {
  std::vector<Intervention> answer;
  for (const ScriptedAction& a : actions_)
    if (a.on_stall == stall.stall_index) {
      answer.push_back(a.action);
      if (answer.back().source.empty()) answer.back().source = "script";
    }
  if (!answer.empty()) return answer;
  Intervention none;
  none.source = "script";
  none.note = "no scripted intervention for stall " + std::to_string(stall.stall_index);
  return {none};
}

Intervention StepScheduleAdvisor::advise(const StallContext& stall) {
  if (next_ == 0) base_step_ = stall.step;
  Intervention i;
  i.source = name();
  if (next_ >= factors_.size()) {
    i.note = "step schedule exhausted";
    return i;
  }
  i.kind = Intervention::Kind::set_step;
  i.step = base_step_ * factors_[next_++];
  return i;
}

std::string ChainAdvisor::name() const {
  std::string s;
  for (const Advisor* a : advisors_) {
    if (!s.empty()) s += '+';
    s += a->name();
  }
  return s;
}

std::vector<Intervention> ChainAdvisor::advise_all(const StallContext& stall) {
  std::vector<Intervention> last;
  for (Advisor* a : advisors_) {
    last = a->advise_all(stall);
    for (Intervention& i : last)
      if (i.source.empty()) i.source = a->name();
    if (std::any_of(last.begin(), last.end(), [](const Intervention& i) { return i.kind != Intervention::Kind::none; }))
      return last;
  }
  return last;
}

Intervention ChainAdvisor::advise(const StallContext& stall) {
  Intervention last;
  for (Advisor* a : advisors_) {
    last = a->advise(stall);
    if (last.kind != Intervention::Kind::none) return last;
  }
  return last;
}

}  // namespace manikin
