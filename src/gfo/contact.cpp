#include "handsim/gfo/contact.h"

namespace handsim::gfo {

const char* to_string(ContactModel model) { return kContactModelNames[static_cast<int>(model)]; }

}  // namespace handsim::gfo
