// The scripted and automatic advisors (the escape through OMPL is in escape.cpp).
#include "manikin/advisor.hpp"

namespace manikin {

Intervention ScriptedAdvisor::advise(const StallContext& stall) {
  for (const ScriptedAction& a : actions_)
    if (a.on_stall == stall.stall_index) {
      Intervention i = a.action;
      i.source = "script";
      return i;
    }
  Intervention none;
  none.source = "script";
  none.note = "no scripted intervention for stall " + std::to_string(stall.stall_index);
  return none;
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

Intervention ChainAdvisor::advise(const StallContext& stall) {
  Intervention last;
  for (Advisor* a : advisors_) {
    last = a->advise(stall);
    if (last.kind != Intervention::Kind::none) return last;
  }
  return last;
}

}  // namespace manikin
