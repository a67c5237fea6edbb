#include "handsim/gfo/contact.h"

namespace handsim::gfo {

const char* to_string(ContactModel model) {
  return model == ContactModel::kPoint ? "point" : "soft";
}

}  // namespace handsim::gfo
